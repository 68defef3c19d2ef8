#include "report/cloud_sample.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "io/trajectory_io.h"
#include "map/map_io.h"

namespace cmap::report {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path TempFile(const std::string& name) {
  return fs::temp_directory_path() / ("cmap_cloud_sample_test_" + std::to_string(::getpid()) + "_" + name);
}

// n voxels at (i, 2i, -i), robot i % 3: the file map/map_io.h writes.
map::VoxelCloud Cloud(int n) {
  map::VoxelCloud cloud;
  cloud.points_in_world.resize(3, n);
  for (int i = 0; i < n; ++i) {
    cloud.points_in_world.col(i) << static_cast<float>(i), 2.0f * i, -1.0f * i;
    cloud.majority_robot.push_back(i % 3);
    cloud.point_count.push_back(1);
  }
  return cloud;
}

TEST(ReadCloudSample, ReadsTheMapsPlyBackExactlyWhenUnderTheLimit) {
  const fs::path path = TempFile("all.ply");
  ASSERT_TRUE(map::WriteCloudPly(path.string(), Cloud(10)).ok());
  auto sample = ReadCloudSample(path.string(), 100);
  ASSERT_TRUE(sample.ok()) << sample.status().ToString();
  EXPECT_EQ(sample->total_points, 10u);
  ASSERT_EQ(sample->xyz_in_world.cols(), 10);
  EXPECT_FLOAT_EQ(sample->xyz_in_world(0, 7), 7.0f);
  EXPECT_FLOAT_EQ(sample->xyz_in_world(1, 7), 14.0f);
  EXPECT_FLOAT_EQ(sample->xyz_in_world(2, 7), -7.0f);
  const map::Rgb colour = map::RobotColour(7 % 3);
  for (int a = 0; a < 3; ++a) EXPECT_EQ(sample->rgb(a, 7), colour[a]);
  fs::remove(path);
}

TEST(ReadCloudSample, KeepsEveryKthPointToStayUnderTheLimit) {
  const fs::path path = TempFile("many.ply");
  ASSERT_TRUE(map::WriteCloudPly(path.string(), Cloud(1001)).ok());
  auto sample = ReadCloudSample(path.string(), 100);
  ASSERT_TRUE(sample.ok()) << sample.status().ToString();
  EXPECT_EQ(sample->total_points, 1001u);
  // k = ceil(1001 / 100) = 11: points 0, 11, ..., 990.
  ASSERT_EQ(sample->xyz_in_world.cols(), 91);
  EXPECT_FLOAT_EQ(sample->xyz_in_world(0, 1), 11.0f);
  EXPECT_FLOAT_EQ(sample->xyz_in_world(0, 90), 990.0f);
  fs::remove(path);
}

TEST(ReadCloudSample, RejectsOtherFormatsAndTruncatedFiles) {
  const fs::path path = TempFile("bad.ply");
  const std::pair<std::string, std::string> cases[] = {
      {"not a ply", "not a PLY file"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n", "binary_little_endian"},
      {"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
       "property float z\nend_header\n",
       "uchar red"},
      {"ply\nformat binary_little_endian 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
       "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\nabc",
       "shorter than its header"},
      {"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty list uchar int idx\nend_header\n",
       "not a scalar"},
  };
  for (const auto& [text, expected] : cases) {
    ASSERT_TRUE(WriteFileAtomically(path.string(), text).ok());
    auto sample = ReadCloudSample(path.string(), 10);
    ASSERT_FALSE(sample.ok()) << text;
    EXPECT_EQ(sample.status().code(), StatusCode::kInvalidArgument);
    EXPECT_THAT(sample.status().message(), HasSubstr(expected)) << text;
  }
  fs::remove(path);
}

}  // namespace
}  // namespace cmap::report

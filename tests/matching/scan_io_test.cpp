#include "matching/scan_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "test_paths.h"

namespace cmap::matching {
namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

TEST(ReadPointCloud, ReadsBinaryPcd) {
  const auto path = cmap::testing::SharedData("pointclouds_lidar_gicp/fast_gicp/251370668.pcd");
  const StatusOr<PointCloud> cloud = ReadPointCloud(path.string());
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
  EXPECT_EQ(cloud->size(), 69088u);  // as its README states
  EXPECT_FALSE(cloud->has_color());
}

TEST(ReadPointCloud, ReadsColourPcd) {
  const auto path = cmap::testing::SharedData("pointclouds_pcl/test/milk_color.pcd");
  const StatusOr<PointCloud> cloud = ReadPointCloud(path.string());
  ASSERT_TRUE(cloud.ok()) << cloud.status().ToString();
  EXPECT_EQ(cloud->size(), 13704u);
  EXPECT_EQ(cloud->colors.size(), cloud->size());
}

TEST(ReadPointCloud, ReadsLibpointmatcherCsvWithAndWithoutHeader) {
  const auto dir = cmap::testing::SharedData("pointclouds_libpointmatcher");
  const StatusOr<PointCloud> with_header = ReadPointCloud((dir / "car_cloud400.csv").string());
  ASSERT_TRUE(with_header.ok()) << with_header.status().ToString();
  EXPECT_EQ(with_header->size(), 24989u);  // as its README states
  EXPECT_NEAR(with_header->points[0].x(), -3.5376f, 1e-5f);
  const StatusOr<PointCloud> plain = ReadPointCloud((dir / "car_cloud401.csv").string());
  ASSERT_TRUE(plain.ok()) << plain.status().ToString();
  EXPECT_EQ(plain->size(), 25193u);
  EXPECT_NEAR(plain->points[0].x(), 2.6247663f, 1e-6f);
}

TEST(ReadPointCloud, MalformedTextNamesTheLine) {
  const std::string path = WriteTemp("cmap_bad_cloud.xyz", "1 2 3\n4 5 6\n7 eight 9\n");
  const StatusOr<PointCloud> cloud = ReadPointCloud(path);
  ASSERT_FALSE(cloud.ok());
  EXPECT_NE(cloud.status().message().find(":3:"), std::string::npos) << cloud.status().message();
}

TEST(ReadPointCloud, MissingFilesAreNotFound) {
  EXPECT_EQ(ReadPointCloud("/nonexistent/a.pcd").status().code(), StatusCode::kNotFound);
  EXPECT_EQ(ReadPointCloud("/nonexistent/a.csv").status().code(), StatusCode::kNotFound);
}

// PCL's own reader crashes on this file; ours must return an error.
TEST(ReadPointCloud, TextThatIsNotAPcdIsAnErrorNotACrash) {
  const std::string garbage = WriteTemp("cmap_garbage.pcd", "not a pcd file\n");
  const StatusOr<PointCloud> cloud = ReadPointCloud(garbage);
  ASSERT_FALSE(cloud.ok());
  EXPECT_NE(cloud.status().message().find("not a PCD file"), std::string::npos);
}

}  // namespace
}  // namespace cmap::matching

#include "io/trajectory_io.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "test_paths.h"

namespace cmap {
namespace {

// What a crash between the temporary write and the rename leaves behind:
// only another process's temporaries of that very file are removed.
TEST(TrajectoryIo, RemovesOnlyStaleTemporariesOfTheFile) {
  testing::ScratchDir dir("cmap_stale_tmp");
  const std::string path = (dir.path() / "state.json").string();
  ASSERT_TRUE(WriteFileAtomically(path, "{}\n").ok());
  const std::string mine = path + ".tmp." + std::to_string(::getpid());
  for (const std::string& name : {path + ".tmp.123", path + ".tmp.456", mine, path + ".tmp.abc",
                                  (dir.path() / "status.json.tmp.123").string()}) {
    std::ofstream(name) << "torn";
  }
  EXPECT_EQ(RemoveStaleTemporaries(path), 2);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp.123"));
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp.456"));
  EXPECT_TRUE(std::filesystem::exists(mine)) << "this process's own write in progress";
  EXPECT_TRUE(std::filesystem::exists(path + ".tmp.abc")) << "not a name WriteFileAtomically makes";
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "status.json.tmp.123")) << "another file's";
  EXPECT_TRUE(std::filesystem::exists(path));
  EXPECT_EQ(RemoveStaleTemporaries(path), 0);
}

TEST(TrajectoryIo, TumRoundTrips) {
  Trajectory t;
  for (int i = 0; i < 5; ++i) {
    StampedPose p;
    p.stamp_s = 100.0 + 0.1 * i;
    p.T_world_body = Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ())),
                           Eigen::Vector3d(i, 2.0 * i, -0.5 * i));
    t.push_back(p);
  }
  const auto path = (std::filesystem::temp_directory_path() / "cmap_tum_roundtrip.tum").string();
  ASSERT_TRUE(WriteTum(path, t).ok());
  auto back = ReadTum(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back->size(), t.size());
  for (size_t i = 0; i < t.size(); ++i) {
    EXPECT_NEAR((*back)[i].stamp_s, t[i].stamp_s, 1e-9);
    EXPECT_LT(TranslationDistance((*back)[i].T_world_body, t[i].T_world_body), 1e-7);
    EXPECT_LT(RotationAngle((*back)[i].T_world_body, t[i].T_world_body), 1e-7);
  }
  std::filesystem::remove(path);
}

TEST(TrajectoryIo, TumErrorsNameFileAndLine) {
  auto r = ParseTum("# header\n0 0 0 0 0 0 0 1\n1 2 3\n", "x.tum");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("x.tum:3"), std::string::npos) << r.status().message();
  r = ParseTum("0 0 0 0 0 0 0 1 9\n", "y.tum");
  EXPECT_NE(r.status().message().find("y.tum:1"), std::string::npos);
  r = ParseTum("0 nan 0 0 0 0 0 1\n", "z.tum");
  EXPECT_FALSE(r.ok());
  r = ParseTum("0 0 0 0 0 0 0 2\n", "q.tum");
  EXPECT_NE(r.status().message().find("quaternion"), std::string::npos);
  EXPECT_EQ(ReadTum("/nonexistent/file.tum").status().code(), StatusCode::kNotFound);
}

TEST(TrajectoryIo, KittiWritesTwelveValuesPerLine) {
  Trajectory t(2);
  t[1].T_world_body.translation = {1, 2, 3};
  const auto path = (std::filesystem::temp_directory_path() / "cmap_kitti.txt").string();
  ASSERT_TRUE(WriteKitti(path, t).ok());
  auto text = ReadFileToString(path);
  ASSERT_TRUE(text.ok());
  EXPECT_EQ(*text, "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 2 0 0 1 3\n");
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace cmap

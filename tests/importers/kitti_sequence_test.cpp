#include "importers/kitti_sequence.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "importers/kitti_import.h"
#include "test_paths.h"

namespace cmap::importers {
namespace {

namespace fs = std::filesystem;

void ExpectPoseNear(const Pose3& actual, const Pose3& expected, double tolerance) {
  EXPECT_LT(TranslationDistance(actual, expected), tolerance)
      << actual.translation.transpose() << " vs " << expected.translation.transpose();
  EXPECT_LT(RotationAngle(actual, expected), tolerance)
      << actual.rotation.coeffs().transpose() << " vs " << expected.rotation.coeffs().transpose();
}

const Pose3 kNominalTr = KittiWriteOptions{}.T_cam0_velo;

// KITTI's camera is x right, y down, z forward: driving ahead is +z, a left turn turns about
// camera -y. In the velodyne frame (x forward, y left, z up) they are +x and about +z.
TEST(VelodynePoses, TurnKittiCameraMotionIntoZUpVelodyneMotion) {
  const double yaw = 0.4;
  const std::vector<Pose3> camera = {
      Pose3::Identity(),
      Pose3(Eigen::Matrix3d::Identity(), {0, 0, 2.0}),
      Pose3(Eigen::Matrix3d(Eigen::AngleAxisd(yaw, -Eigen::Vector3d::UnitY())), Eigen::Vector3d::Zero())};
  const Pose3 Tr_rotation(kNominalTr.R(), Eigen::Vector3d::Zero());
  const std::vector<Pose3> velo = VelodynePoses(Tr_rotation, camera);
  ASSERT_EQ(velo.size(), 3u);
  ExpectPoseNear(velo[0], Pose3::Identity(), 1e-12);
  ExpectPoseNear(velo[1], Pose3(Eigen::Matrix3d::Identity(), {2.0, 0, 0}), 1e-12);
  ExpectPoseNear(velo[2], Pose3(Eigen::Matrix3d(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())), {0, 0, 0}),
                 1e-12);
  // With the mount's offset, the velodyne turns about its own axis, not the camera's.
  const std::vector<Pose3> offset = VelodynePoses(kNominalTr, {camera[0], camera[2]});
  EXPECT_NEAR(sim::YawOf(offset[1].rotation), yaw, 1e-12);
}

// A three-scan folder written by hand, each file replaceable by a test.
struct Folder {
  cmap::testing::ScratchDir scratch{"cmap_kitti_sequence_test"};
  fs::path dir = scratch.path() / "seq";
  Folder() {
    fs::create_directories(dir / "velodyne");
    for (int i = 0; i < 3; ++i) {
      ScanCloud cloud;
      cloud.xyz = Eigen::Matrix3Xf::Random(3, 50 + i) * 20.f;
      EXPECT_TRUE(WriteKittiScan((dir / "velodyne" / ("00000" + std::to_string(i) + ".bin")).string(), cloud).ok());
    }
    Write("times.txt", "0.000000e+00\n1.036224e-01\n2.072448e-01\n");
    Write("calib.txt",
          "P0: 7.18856e+02 0 6.071928e+02 0 0 7.18856e+02 1.852157e+02 0 0 0 1 0\n"
          "Tr: 0 -1 0 -0.012 0 0 -1 -0.054 1 0 0 -0.292\n");
    Write("poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 0.8\n1 0 0 0 0 1 0 0 0 0 1 1.6\n");
  }
  void Write(const std::string& name, const std::string& text) const { std::ofstream(dir / name) << text; }
  Status Read() const { return ReadKittiSequence(dir.string()).status(); }
};

void ExpectRefused(const Status& status, const std::string& reason) {
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find(reason), std::string::npos) << status.message() << "\nlacks: " << reason;
}

TEST(ReadKittiSequence, ReadsAWellFormedFolder) {
  const Folder f;
  auto seq = ReadKittiSequence(f.dir.string());
  ASSERT_TRUE(seq.ok()) << seq.status().ToString();
  EXPECT_EQ(seq->scan_paths.size(), 3u);
  EXPECT_DOUBLE_EQ(seq->stamps_s[1], 1.036224e-01);
  ExpectPoseNear(seq->T_cam0_velo, kNominalTr, 1e-12);
  ASSERT_TRUE(seq->T_cam0first_cam0.has_value());
  ExpectPoseNear(VelodynePoses(seq->T_cam0_velo, *seq->T_cam0first_cam0)[2],
                 Pose3(Eigen::Matrix3d::Identity(), {1.6, 0, 0}), 1e-12);
  auto cloud = ReadKittiScan(seq->scan_paths[2]);
  ASSERT_TRUE(cloud.ok());
  EXPECT_EQ(cloud->xyz.cols(), 52);
}

TEST(ReadKittiSequence, RefusesMissingFiles) {
  {
    const Folder f;
    fs::remove(f.dir / "times.txt");
    ExpectRefused(f.Read(), "times.txt is missing");
  }
  {
    const Folder f;
    fs::remove(f.dir / "calib.txt");
    ExpectRefused(f.Read(), "calib.txt is missing");
  }
  {
    const Folder f;
    fs::remove_all(f.dir / "velodyne");
    ExpectRefused(f.Read(), "velodyne is missing");
  }
  {
    const Folder f;
    fs::rename(f.dir / "velodyne" / "000001.bin", f.dir / "velodyne" / "000007.bin");
    ExpectRefused(f.Read(), "000001.bin is missing");
  }
}

TEST(ReadKittiSequence, RefusesMalformedContents) {
  {
    const Folder f;
    std::ofstream(f.dir / "velodyne" / "000001.bin", std::ios::app) << 'x';
    ExpectRefused(f.Read(), "000001.bin: 817 bytes is not a multiple of 16");
  }
  {
    const Folder f;
    f.Write("times.txt", "0\n0.1\n");
    ExpectRefused(f.Read(), "times.txt has 2 stamps but velodyne/ has 3 scans");
  }
  {
    const Folder f;
    f.Write("poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n");
    ExpectRefused(f.Read(), "poses.txt: 1 poses for 3 scans");
  }
  {
    const Folder f;
    f.Write("times.txt", "0\n0.1\n0.1\n");
    ExpectRefused(f.Read(), "times.txt:3: stamp 0.1 does not increase");
  }
  {
    const Folder f;
    f.Write("calib.txt", "Tr: 0 -1 0 -0.012 0 0 -1 -0.054 1 0 0\n");
    ExpectRefused(f.Read(), "calib.txt:1: Tr: expected 12 numbers");
  }
  {
    const Folder f;
    f.Write("calib.txt", "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n");
    ExpectRefused(f.Read(), "no 'Tr:' line");
  }
  {
    const Folder f;
    f.Write("poses.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n2 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 0\n");
    ExpectRefused(f.Read(), "poses.txt:2: the left 3x3 block is not a rotation");
  }
}

TEST(ImportKittiSequence, RefusesAFolderWithoutPosesForWantOfOdometry) {
  const Folder f;
  fs::remove(f.dir / "poses.txt");
  KittiImportOptions options;
  options.robot_name = "car";
  const auto imported = ImportKittiSequence(f.dir.string(), (f.scratch.path() / "data").string(), options);
  ExpectRefused(imported.status(), "KITTI gives no odometry");
  ExpectRefused(imported.status(), "poses.txt");
  EXPECT_FALSE(fs::exists(f.scratch.path() / "data" / "car"));
}

TEST(ImportKittiSequence, TakesOdometryFromATumFileWhenGivenOne) {
  const Folder f;
  fs::remove(f.dir / "poses.txt");
  const fs::path tum = f.scratch.path() / "odometry.tum";
  std::ofstream(tum) << "-0.05 0 0 0 0 0 0 1\n0.1 0.1 0 0 0 0 0 1\n0.3 0.3 0 0 0 0 0 1\n0.4 0.4 0 0 0 0 0 1\n";
  KittiImportOptions options;
  options.robot_name = "car";
  options.odometry_tum = tum.string();
  options.to_scan = 2;
  const fs::path out = f.scratch.path() / "data";
  const auto imported = ImportKittiSequence(f.dir.string(), out.string(), options);
  ASSERT_TRUE(imported.ok()) << imported.status().ToString();
  auto read = ReadDataset(out.string());
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  const RobotDataset& car = read->robots.at(0);
  EXPECT_FALSE(car.has_groundtruth());
  EXPECT_FALSE(car.T_world_odom.has_value());
  ASSERT_EQ(car.odometry.size(), 3u);  // from the sample before stamp 0 to the one after 0.1036
  EXPECT_DOUBLE_EQ(car.odometry.front().stamp_s, -0.05);
  EXPECT_DOUBLE_EQ(car.odometry.back().stamp_s, 0.3);
  options.robot_name = "late";
  options.to_scan.reset();
  std::ofstream(tum) << "0.1 0 0 0 0 0 0 1\n0.3 0 0 0 0 0 0 1\n";
  ExpectRefused(ImportKittiSequence(f.dir.string(), out.string(), options).status(),
                "odometry does not span the scans' stamps");
}

TEST(ImportKittiSequence, RefusesASliceOutsideTheSequence) {
  const Folder f;
  KittiImportOptions options;
  options.robot_name = "car";
  options.from_scan = 2;
  options.to_scan = 2;
  const std::string out = (f.scratch.path() / "data").string();
  ExpectRefused(ImportKittiSequence(f.dir.string(), out, options).status(), "not a non-empty slice");
  options.to_scan = 4;
  ExpectRefused(ImportKittiSequence(f.dir.string(), out, options).status(), "of the sequence's 3 scans");
}

}  // namespace
}  // namespace cmap::importers

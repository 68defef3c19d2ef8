#include "importers/kitti_import.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "importers/kitti_sequence.h"
#include "io/dataset.h"
#include "simulation/simulator.h"
#include "test_paths.h"

namespace cmap::importers {
namespace {

namespace fs = std::filesystem;

// A Tr with a mount offset and a tilt, so a conversion that ignored either would show.
Pose3 TiltedTr() {
  return Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(0.02, Eigen::Vector3d(1, 2, 3).normalized())) *
                   KittiWriteOptions{}.T_cam0_velo.rotation,
               Eigen::Vector3d(0.1, -0.05, -0.3));
}

// 12 s of lunar_team, its robot reu1 (lidar) written as a KITTI folder with TiltedTr and
// imported once whole into `dataset`. One per process.
struct Recording {
  cmap::testing::ScratchDir scratch{"cmap_kitti_import_test"};
  RobotDataset reu1;
  fs::path kitti = scratch.path() / "kitti";
  fs::path dataset = scratch.path() / "imported";
  Pose3 T_cam0_velo = TiltedTr();
  Recording() {
    auto scenario =
        sim::LoadScenario((cmap::testing::SourceDir() / "configs/scenarios/lunar_team.yaml").string());
    EXPECT_TRUE(scenario.ok()) << scenario.status().ToString();
    scenario->duration_s = 12.0;
    scenario->world.size_m = 200;
    sim::SimulationOptions options;
    options.out_dir = (scratch.path() / "sim").string();
    EXPECT_TRUE(sim::RunSimulation(*scenario, options).ok());
    auto read = ReadDataset(options.out_dir);
    EXPECT_TRUE(read.ok()) << read.status().ToString();
    if (read.ok()) reu1 = read->robots.at(0);
    EXPECT_EQ(reu1.name, "reu1");
    const Status written = WriteKittiSequence(kitti.string(), reu1, {T_cam0_velo});
    EXPECT_TRUE(written.ok()) << written.ToString();
    KittiImportOptions import;
    import.robot_name = "car";
    import.odometry_seed = 5;
    const auto imported = ImportKittiSequence(kitti.string(), dataset.string(), import);
    EXPECT_TRUE(imported.ok()) << imported.status().ToString();
  }
};

const Recording& Shared() {
  static const Recording recording;
  return recording;
}

const RobotDataset& Imported() {
  static const RobotDataset robot = [] {
    auto read = ReadDataset(Shared().dataset.string());
    EXPECT_TRUE(read.ok()) << read.status().ToString();
    return read.ok() ? read->robots.at(0) : RobotDataset{};
  }();
  return robot;
}

// The simulator's sensor pose at scan i in the frame of its sensor at scan 0: what the
// importer's ground truth must be, its world being the velodyne frame at scan 0.
Pose3 TrueVelodynePose(const RobotDataset& sim, int i) {
  const auto at = [&](int k) { return sim.groundtruth.at(k).T_world_body * sim.sensor.T_body_sensor; };
  return at(0).Inverse() * at(i);
}

TEST(ImportKittiSequence, GivesBackTheSimulatorsScansStampsAndSensorTrajectory) {
  const RobotDataset& sim = Shared().reu1;
  const RobotDataset& car = Imported();
  ASSERT_GT(sim.scan_paths.size(), 100u);
  ASSERT_EQ(car.scan_paths.size(), sim.scan_paths.size());
  ASSERT_EQ(car.groundtruth.size(), sim.scan_paths.size());
  EXPECT_LT(TranslationDistance(car.sensor.T_body_sensor, Pose3::Identity()), 1e-12);
  EXPECT_LT(RotationAngle(car.sensor.T_body_sensor, Pose3::Identity()), 1e-12);
  EXPECT_EQ(car.sensor.kind, SensorKind::kLidar);
  EXPECT_NEAR(car.sensor.rate_hz, sim.sensor.rate_hz, 1e-6);
  for (size_t i = 0; i < sim.scan_paths.size(); ++i) {
    EXPECT_NEAR(car.scan_stamps[i], sim.scan_stamps[i], 1e-9) << "scan " << i;
    EXPECT_NEAR(car.groundtruth[i].stamp_s, sim.scan_stamps[i], 1e-9) << "scan " << i;
    const Pose3 expected = TrueVelodynePose(sim, int(i));
    EXPECT_LT(TranslationDistance(car.groundtruth[i].T_world_body, expected), 1e-6) << "scan " << i;
    EXPECT_LT(RotationAngle(car.groundtruth[i].T_world_body, expected), 1e-6) << "scan " << i;
  }
  for (size_t i : {size_t(0), sim.scan_paths.size() / 2, sim.scan_paths.size() - 1}) {
    auto a = ReadScan(sim.scan_paths[i]);
    auto b = ReadScan(car.scan_paths[i]);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_TRUE(a->xyz == b->xyz) << "scan " << i;  // float for float
  }
}

TEST(ImportKittiSequence, DrawsSyntheticOdometryThatDriftsFromTheGroundTruth) {
  const RobotDataset& car = Imported();
  ASSERT_TRUE(car.T_world_odom.has_value());
  ASSERT_EQ(car.odometry.size(), car.groundtruth.size());
  const Pose3 end = *car.T_world_odom * car.odometry.back().T_world_body;
  const double error_m = TranslationDistance(end, car.groundtruth.back().T_world_body);
  EXPECT_GT(error_m, 0.0);
  EXPECT_LT(error_m, 0.2 * sim::PathLength(car.groundtruth));
  EXPECT_EQ(car.odometry.front().stamp_s, car.scan_stamps.front());
}

// Median distance from points of `moved` (every 20th), placed by T_target_moved, to their
// nearest neighbour in `target`.
double MedianNearestNeighbour(const ScanCloud& target, const ScanCloud& moved, const Pose3& T_target_moved) {
  std::vector<double> distances;
  for (Eigen::Index i = 0; i < moved.xyz.cols(); i += 20) {
    const Eigen::Vector3d p = T_target_moved * Eigen::Vector3d(moved.xyz.col(i).cast<double>());
    const Eigen::Matrix3Xf d = target.xyz.colwise() - p.cast<float>();
    distances.push_back(std::sqrt(double(d.colwise().squaredNorm().minCoeff())));
  }
  std::nth_element(distances.begin(), distances.begin() + distances.size() / 2, distances.end());
  return distances[distances.size() / 2];
}

// A KITTI folder written by hand around a known drive: a random cloud of world points seen
// from velodyne poses that go ahead and turn left, each scan the points within 25 m in that
// scan's velodyne frame with 1 cm noise, and poses.txt as KITTI has it (camera 0 in the
// first camera frame, through a tilted, offset Tr).
struct KnownDrive {
  cmap::testing::ScratchDir scratch{"cmap_kitti_known_drive"};
  fs::path dir = scratch.path() / "seq";
  std::vector<Pose3> T_world_velo;
  KnownDrive() {
    fs::create_directories(dir / "velodyne");
    sim::Rng rng(3);
    Eigen::Matrix3Xd world(3, 20000);
    for (Eigen::Index k = 0; k < world.cols(); ++k)
      world.col(k) << rng.Uniform(-30, 30), rng.Uniform(-30, 30), rng.Uniform(-2, 3);
    const Pose3 Tr = TiltedTr();
    std::string times, poses;
    for (int i = 0; i < 6; ++i) {
      T_world_velo.push_back(Pose3(Eigen::Matrix3d(Eigen::AngleAxisd(0.08 * i, Eigen::Vector3d::UnitZ())),
                                   Eigen::Vector3d(0.9 * i, 0.03 * i * i, 0.01 * i)));
      ScanCloud scan;
      std::vector<Eigen::Vector3f> points;
      for (Eigen::Index k = 0; k < world.cols(); ++k) {
        const Eigen::Vector3d p = T_world_velo[i].Inverse() * Eigen::Vector3d(world.col(k));
        if (p.norm() < 25) points.push_back((p + 0.01 * Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal())).cast<float>());
      }
      scan.xyz.resize(3, Eigen::Index(points.size()));
      for (size_t k = 0; k < points.size(); ++k) scan.xyz.col(Eigen::Index(k)) = points[k];
      EXPECT_TRUE(WriteKittiScan((dir / "velodyne" / ("00000" + std::to_string(i) + ".bin")).string(), scan).ok());
      times += std::to_string(0.1 * i) + "\n";
      const Eigen::Matrix4d P = (Tr * T_world_velo[i] * Tr.Inverse()).Matrix();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) poses += fmt::format("{:.12e}{}", P(r, c), r == 2 && c == 3 ? "\n" : " ");
    }
    std::ofstream(dir / "times.txt") << times;
    std::ofstream(dir / "poses.txt") << poses;
    const Eigen::Matrix4d M = Tr.Matrix();
    std::ofstream calib(dir / "calib.txt");
    calib << "Tr:";
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) calib << fmt::format(" {:.12e}", M(r, c));
    calib << "\n";
  }
};

// The converted poses register the scans of the known drive on each other: scan i+2 moved
// into scan i's frame by the imported ground truth lies on it (to the noise), much closer
// than with no motion or with poses.txt read without the Tr conjugation.
TEST(ImportKittiSequence, GroundTruthRegistersScansOnEachOther) {
  const KnownDrive drive;
  KittiImportOptions options;
  options.robot_name = "car";
  const fs::path out = drive.scratch.path() / "data";
  const auto imported = ImportKittiSequence(drive.dir.string(), out.string(), options);
  ASSERT_TRUE(imported.ok()) << imported.status().ToString();
  auto read = ReadDataset(out.string());
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  const RobotDataset& car = read->robots.at(0);
  auto seq = ReadKittiSequence(drive.dir.string());
  ASSERT_TRUE(seq.ok() && seq->T_cam0first_cam0.has_value());
  for (int i = 0; i + 2 < 6; ++i) {
    auto a = ReadScan(car.scan_paths.at(i));
    auto b = ReadScan(car.scan_paths.at(i + 2));
    ASSERT_TRUE(a.ok() && b.ok());
    const Pose3 T_i_j = car.groundtruth[i].T_world_body.Inverse() * car.groundtruth[i + 2].T_world_body;
    EXPECT_LT(TranslationDistance(T_i_j, drive.T_world_velo[i].Inverse() * drive.T_world_velo[i + 2]), 1e-6);
    const Pose3 raw = (*seq->T_cam0first_cam0)[i].Inverse() * (*seq->T_cam0first_cam0)[i + 2];
    const double registered = MedianNearestNeighbour(*a, *b, T_i_j);
    EXPECT_LT(registered, 0.05) << "scans " << i << ", " << i + 2;
    EXPECT_LT(5 * registered, MedianNearestNeighbour(*a, *b, Pose3::Identity())) << "scan " << i;
    EXPECT_LT(5 * registered, MedianNearestNeighbour(*a, *b, raw)) << "scan " << i;
  }
}

// --from/--to cut the sequence into robots of one dataset: each keeps its stamps and its
// place in the sequence's world; names and ids already there are refused.
TEST(ImportKittiSequence, SlicesTheSequenceIntoRobotsOfOneDataset) {
  const cmap::testing::ScratchDir out("cmap_kitti_slices");
  const std::string kitti = Shared().kitti.string();
  const RobotDataset& whole = Imported();
  KittiImportOptions options;
  options.robot_name = "first";
  options.to_scan = 40;
  ASSERT_TRUE(ImportKittiSequence(kitti, out.path().string(), options).ok());
  options.robot_name = "second";
  options.from_scan = 40;
  options.to_scan.reset();
  auto second = ImportKittiSequence(kitti, out.path().string(), options);
  ASSERT_TRUE(second.ok()) << second.status().ToString();
  EXPECT_EQ(second->robot_id, 2);
  EXPECT_FALSE(second->created_dataset);
  auto read = ReadDataset(out.path().string());
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  ASSERT_EQ(read->robots.size(), 2u);
  const RobotDataset& a = read->robots[0];
  const RobotDataset& b = read->robots[1];
  EXPECT_EQ(a.scan_paths.size(), 40u);
  EXPECT_EQ(b.scan_paths.size(), whole.scan_paths.size() - 40);
  EXPECT_EQ(a.scan_stamps.back(), whole.scan_stamps[39]);
  EXPECT_EQ(b.scan_stamps.front(), whole.scan_stamps[40]);
  EXPECT_LT(TranslationDistance(b.groundtruth.front().T_world_body, whole.groundtruth[40].T_world_body), 1e-6);
  auto first_of_b = ReadScan(b.scan_paths.front());
  auto scan_40 = ReadScan(whole.scan_paths[40]);
  ASSERT_TRUE(first_of_b.ok() && scan_40.ok());
  EXPECT_TRUE(first_of_b->xyz == scan_40->xyz);

  options.robot_id = 7;
  const Status same_name = ImportKittiSequence(kitti, out.path().string(), options).status();
  EXPECT_NE(same_name.message().find("already has a robot 'second'"), std::string::npos) << same_name.message();
  options.robot_name = "third";
  options.robot_id = 1;
  const Status same_id = ImportKittiSequence(kitti, out.path().string(), options).status();
  EXPECT_NE(same_id.message().find("already has robot id 1"), std::string::npos) << same_id.message();
  EXPECT_FALSE(fs::exists(out.path() / "third"));
}

}  // namespace
}  // namespace cmap::importers

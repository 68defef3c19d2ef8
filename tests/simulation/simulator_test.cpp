#include "simulation/simulator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>

#include "io/trajectory_interpolation.h"
#include "map/map_io.h"
#include "test_paths.h"

namespace cmap::sim {
namespace {

namespace fs = std::filesystem;

Scenario Load(const std::string& name) {
  auto s = LoadScenario((cmap::testing::SourceDir() / "configs/scenarios" / name).string());
  EXPECT_TRUE(s.ok()) << s.status().ToString();
  return *s;
}

std::string Bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Every file under `dir` by its path relative to `dir`, with its bytes.
std::map<std::string, std::string> Files(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    if (entry.is_regular_file()) out[fs::relative(entry.path(), dir).string()] = Bytes(entry.path());
  return out;
}

void ExpectSameFiles(const fs::path& a, const fs::path& b) {
  const auto files_a = Files(a), files_b = Files(b);
  ASSERT_EQ(files_a.size(), files_b.size());
  for (const auto& [name, bytes] : files_a) {
    ASSERT_TRUE(files_b.count(name)) << name;
    EXPECT_TRUE(files_b.at(name) == bytes) << name << " differs";
  }
}

double ValueOr0(const std::map<std::string, double>& values, const std::string& robot) {
  return values.count(robot) ? values.at(robot) : 0.0;
}

SimulationSummary RunInto(const Scenario& s, const fs::path& dir, int threads) {
  fs::remove_all(dir);
  SimulationOptions options;
  options.out_dir = dir.string();
  options.num_threads = threads;
  auto summary = RunSimulation(s, options);
  EXPECT_TRUE(summary.ok()) << summary.status().ToString();
  return *summary;
}

// A three-second lunar_team: every robot's files exist and read back through the reader.
TEST(RunSimulation, WritesADatasetItsReaderAccepts) {
  Scenario s = Load("lunar_team.yaml");
  s.duration_s = 3.0;
  s.world.size_m = 200;  // still holds every path; generates 4x faster
  const fs::path dir = fs::temp_directory_path() / "cmap_sim_test_team";
  const SimulationSummary summary = RunInto(s, dir, 2);
  EXPECT_EQ(summary.scans, 3 * 31);
  auto dataset = ReadDataset(dir.string());
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  ASSERT_EQ(dataset->robots.size(), 3u);
  for (const RobotDataset& robot : dataset->robots) {
    ASSERT_EQ(robot.scan_paths.size(), 31u) << robot.name;
    auto scan = ReadScan(robot.scan_paths[15]);
    ASSERT_TRUE(scan.ok()) << scan.status().ToString();
    const bool stereo = robot.sensor.kind == SensorKind::kStereo;
    EXPECT_EQ(scan->has_rgb(), stereo);
    EXPECT_GT(scan->xyz.cols(), stereo ? 5000 : 8000) << robot.name;
    const float max_range =
        float(stereo ? robot.sensor.stereo.max_range_m : robot.sensor.lidar.max_range_m);
    EXPECT_LE(stereo ? scan->xyz.row(2).maxCoeff() : scan->xyz.colwise().norm().maxCoeff(),
              max_range);
    // Ground truth and odometry start together (odometry frame = start pose, gravity-aligned).
    const Pose3 start = *robot.T_world_odom * robot.odometry.front().T_world_body;
    EXPECT_LT(TranslationDistance(start, robot.groundtruth.front().T_world_body), 1e-6);
  }
  // The scenario's reference box, standing on the terrain, for scoring maps.
  ASSERT_TRUE(dataset->reference_box.has_value());
  const ReferenceBox& box = *dataset->reference_box;
  EXPECT_LT((box.center_m.head<2>() - s.world.reference_box.center_m).norm(), 1e-6);
  EXPECT_LT((box.size_m - s.world.reference_box.size_m).norm(), 1e-6);
  EXPECT_NEAR(box.yaw_rad, s.world.reference_box.yaw_deg * M_PI / 180.0, 1e-9);
  EXPECT_GT(box.center_m.z() - 0.5 * box.size_m.z(), -s.world.terrain.hill_amplitude_m - 1.0);
  // The true terrain, for scoring maps: read back, it is the scene's surface.
  ASSERT_EQ(dataset->groundtruth_elevation, "groundtruth_elevation.tif");
  auto truth = map::ReadElevationGeoTiff((dir / dataset->groundtruth_elevation).string());
  ASSERT_TRUE(truth.ok()) << truth.status().ToString();
  EXPECT_EQ(truth->frame, "world");
  EXPECT_NEAR(truth->cell_size_m, 0.2, 1e-9);
  const SimulatedTeam team = SimulateTeam(s);
  int compared = 0;
  for (int iy = 0; iy < truth->size_y(); iy += 37) {
    for (int ix = 0; ix < truth->size_x(); ix += 41) {
      const Eigen::Vector2d xy = truth->CellCentre(ix, iy);
      const Eigen::Vector3f above(float(xy.x()), float(xy.y()), 0.0f);
      const bool under_solid =
          std::any_of(team.world.scene.solids().begin(), team.world.scene.solids().end(),
                      [&](const Solid& solid) {
                        const auto b = solid.Bounds();
                        return above.x() >= b.min().x() && above.x() <= b.max().x() &&
                               above.y() >= b.min().y() && above.y() <= b.max().y();
                      });
      if (under_solid) continue;
      ASSERT_TRUE(truth->observed(ix, iy));
      ASSERT_NEAR(truth->height_m(ix, iy), team.world.scene.HeightAt(above.x(), above.y()), 1e-4);
      ++compared;
    }
  }
  EXPECT_GT(compared, 100);
  // It covers every path plus the margin: the box and each robot's start.
  for (const RobotDataset& robot : dataset->robots)
    EXPECT_TRUE(truth->HeightAt(robot.groundtruth.front().T_world_body.translation.head<2>()));
  EXPECT_NEAR(*truth->HeightAt(box.center_m.head<2>()), box.center_m.z() + 0.5 * box.size_m.z(),
              1e-4);
}

TEST(RunSimulation, IsDeterministicForASeedWhateverTheThreads) {
  Scenario s = Load("lunar_x.yaml");
  s.duration_s = 1.0;
  s.world.size_m = 260;
  const fs::path a = fs::temp_directory_path() / "cmap_sim_test_a";
  const fs::path b = fs::temp_directory_path() / "cmap_sim_test_b";
  RunInto(s, a, 1);
  RunInto(s, b, 2);
  for (const char* file : {"reu1/odometry.tum", "reu2/groundtruth.tum", "reu1/scans/000007.pcd",
                           "reu2/scans/000010.pcd", "reu1/detections.csv"}) {
    EXPECT_EQ(Bytes(a / file), Bytes(b / file)) << file;
  }
  s.seed += 1;
  RunInto(s, b, 2);
  EXPECT_NE(Bytes(a / "reu1/scans/000007.pcd"), Bytes(b / "reu1/scans/000007.pcd"));
  EXPECT_NE(Bytes(a / "reu1/odometry.tum"), Bytes(b / "reu1/odometry.tum"));
}

// The default scenarios are meant to drift like a real rover (the paper's ~2 % line).
// Odometry needs no scans, so the full-length trajectories are checked.
TEST(SimulateTeam, DefaultScenariosDriftOneToThreePercent) {
  for (const char* name : {"lunar_x.yaml", "lunar_team.yaml", "lunar_team_field.yaml"}) {
    const SimulatedTeam team = SimulateTeam(Load(name));
    for (const RobotSummary& r : team.robots) {
      EXPECT_GE(r.relative_drift_percent, 1.0) << name << " " << r.name;
      EXPECT_LE(r.relative_drift_percent, 3.0) << name << " " << r.name;
      EXPECT_GT(r.path_length_m, 180.0) << name << " " << r.name;  // a few hundred metres
      EXPECT_LE(r.frames, 3001) << name << " " << r.name;          // at most 5 min at 10 Hz
      std::cout << name << " " << r.name << ": " << r.path_length_m << " m, drift "
                << r.relative_drift_percent << " %, endpoint " << r.endpoint_drift_percent << " %, "
                << r.detections << " detections\n";
    }
  }
}

// In the X crossing each robot sees the other while they pass.
TEST(SimulateTeam, CrossingRobotsDetectEachOther) {
  const SimulatedTeam team = SimulateTeam(Load("lunar_x.yaml"));
  for (const RobotDataset& robot : team.dataset.robots) {
    ASSERT_FALSE(robot.detections.empty()) << robot.name;
    for (const RobotDetection& d : robot.detections) {
      EXPECT_NE(d.target, robot.name);
      EXPECT_LE(d.T_observer_target.translation.norm(), 21.0);
    }
  }
}

// In lunar_team every robot, the narrow-view stereo one included, sees and is seen.
TEST(SimulateTeam, EveryTeamRobotSeesAndIsSeen) {
  const SimulatedTeam team = SimulateTeam(Load("lunar_team.yaml"));
  std::map<std::string, int> seen;
  for (const RobotDataset& robot : team.dataset.robots) {
    EXPECT_FALSE(robot.detections.empty()) << robot.name;
    for (const RobotDetection& d : robot.detections) ++seen[d.target];
  }
  for (const RobotDataset& robot : team.dataset.robots)
    EXPECT_GT(seen[robot.name], 0) << robot.name;
}

// outliers.false_detections adds exactly that many detections over the team,
// each far from what the ground truth says the two robots' relative pose was,
// and leaves every true detection as it was (a random stream of their own).
TEST(SimulateTeam, FalseDetectionsOnRequestLeaveTheTrueOnesAlone) {
  const Scenario clean = Load("lunar_team.yaml");
  Scenario spoiled = clean;
  spoiled.outliers.false_detections = 10;
  const SimulatedTeam a = SimulateTeam(clean), b = SimulateTeam(spoiled);
  std::map<std::string, const Trajectory*> truth;
  for (const RobotDataset& r : b.dataset.robots) truth[r.name] = &r.groundtruth;
  auto pose_at = [](const Trajectory& t, double stamp) {
    for (const StampedPose& p : t)
      if (std::abs(p.stamp_s - stamp) < 1e-3) return p.T_world_body;
    ADD_FAILURE() << "no pose at " << stamp;
    return Pose3();
  };
  int extra = 0;
  for (std::size_t r = 0; r < a.dataset.robots.size(); ++r) {
    const auto& before = a.dataset.robots[r].detections;
    const auto& after = b.dataset.robots[r].detections;
    std::size_t matched = 0;
    for (const RobotDetection& d : after) {
      const bool kept = matched < before.size() && before[matched].stamp_s == d.stamp_s &&
                        before[matched].target == d.target &&
                        before[matched].T_observer_target.translation == d.T_observer_target.translation;
      if (kept) {
        ++matched;
        continue;
      }
      ++extra;
      const Pose3 T_true = pose_at(*truth.at(d.observer), d.stamp_s).Inverse() * pose_at(*truth.at(d.target), d.stamp_s);
      EXPECT_GT((T_true.translation - d.T_observer_target.translation).norm(), 15.0) << d.observer << " at " << d.stamp_s;
      EXPECT_LE(d.T_observer_target.translation.norm(), 21.0);
    }
    EXPECT_EQ(matched, before.size()) << "a true detection changed";
  }
  EXPECT_EQ(extra, 10);
}

TEST(LoadScenario, ReadsTheOutliersSectionAndRefusesWhatItDoesNotKnow) {
  const cmap::testing::ScratchDir scratch("cmap_outliers_scenario");
  const fs::path& dir = scratch.path();
  const std::string base = Bytes(cmap::testing::SourceDir() / "configs/scenarios/lunar_x.yaml");
  std::ofstream(dir / "ok.yaml") << base << "\noutliers: {false_detections: 7, false_team_matches: 5}\n";
  std::ofstream(dir / "bad.yaml") << base << "\noutliers: {false_loop_closures: 7}\n";
  std::ofstream(dir / "negative.yaml") << base << "\noutliers: {false_detections: -1}\n";
  std::ofstream(dir / "negative_matches.yaml") << base << "\noutliers: {false_team_matches: -1}\n";
  auto ok = LoadScenario((dir / "ok.yaml").string());
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ(ok->outliers.false_detections, 7);
  EXPECT_EQ(ok->outliers.false_team_matches, 5);
  auto bad = LoadScenario((dir / "bad.yaml").string());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("false_loop_closures"), std::string::npos) << bad.status().ToString();
  for (const char* name : {"negative.yaml", "negative_matches.yaml"}) {
    auto negative = LoadScenario((dir / name).string());
    ASSERT_FALSE(negative.ok()) << name;
    EXPECT_NE(negative.status().message().find("must be in [0, 100000]"), std::string::npos) << negative.status().ToString();
  }
}

// An empty recording section is the idealised recording: not a byte differs.
TEST(RunSimulation, AnEmptyRecordingSectionChangesNoByte) {
  const cmap::testing::ScratchDir scratch("cmap_sim_empty_recording");
  const fs::path& dir = scratch.path();
  std::ofstream(dir / "empty.yaml")
      << Bytes(cmap::testing::SourceDir() / "configs/scenarios/lunar_team.yaml") << "\nrecording:\n";
  Scenario plain = Load("lunar_team.yaml");
  auto empty = LoadScenario((dir / "empty.yaml").string());
  ASSERT_TRUE(empty.ok()) << empty.status().ToString();
  for (Scenario* s : {&plain, &*empty}) {
    s->duration_s = 1.5;
    s->world.size_m = 200;
    s->source_path = plain.source_path;  // dataset.yaml names it
  }
  RunInto(plain, dir / "plain", 2);
  RunInto(*empty, dir / "empty", 2);
  ExpectSameFiles(dir / "plain", dir / "empty");
}

// lunar_team_field's stamps: odometry at 50 Hz, ground truth with it on the true clock, scans
// within the jitter of their nominal times on the robot's clock, each robot driving from its
// start, and detections stamped on the observer's clock with the relative pose at that instant.
TEST(SimulateTeam, AFieldRecordingIsStampedAsConfigured) {
  Scenario s = Load("lunar_team_field.yaml");
  s.duration_s = 40.0;
  s.world.size_m = 200;
  const RecordingOptions& rec = s.recording;
  ASSERT_EQ(rec.odometry_rate_hz, 50.0);
  ASSERT_GT(rec.scan_stamp_jitter_s, 0.0);
  const SimulatedTeam team = SimulateTeam(s);
  std::map<std::string, const RobotDataset*> by_name;
  for (const RobotDataset& robot : team.dataset.robots) by_name[robot.name] = &robot;
  std::map<std::string, int> detections;
  for (const RobotDataset& robot : team.dataset.robots) {
    const double start = ValueOr0(rec.robot_start_s, robot.name);
    const double offset = ValueOr0(rec.clock_offsets_s, robot.name);
    const double true_start = rec.start_epoch_s + start;
    const Trajectory& odom = robot.odometry;
    const Trajectory& gt = robot.groundtruth;
    ASSERT_EQ(gt.size(), odom.size()) << robot.name;
    for (size_t k = 1; k < odom.size(); ++k) {
      ASSERT_NEAR(odom[k].stamp_s - odom[k - 1].stamp_s, 0.02, 1e-6) << robot.name << " " << k;
      ASSERT_NEAR(gt[k].stamp_s, odom[k].stamp_s - offset, 1e-6) << robot.name << " " << k;
    }
    ASSERT_EQ(robot.scan_stamps.size(), size_t(s.duration_s * 10 + 1)) << robot.name;
    int jittered = 0;
    for (size_t k = 0; k < robot.scan_stamps.size(); ++k) {
      const double off_nominal = robot.scan_stamps[k] - (true_start + offset + k / robot.sensor.rate_hz);
      EXPECT_LE(std::abs(off_nominal), rec.scan_stamp_jitter_s + 1e-6) << robot.name << " " << k;
      jittered += std::abs(off_nominal) > 0.1 * rec.scan_stamp_jitter_s;
    }
    EXPECT_GT(jittered, 150) << robot.name;
    // Standing at the start pose until its start time, then driving.
    const auto at_start = PoseAt(gt, true_start, 0.1), later = PoseAt(gt, true_start + 2.0, 0.1);
    ASSERT_TRUE(at_start.ok() && later.ok()) << robot.name;
    EXPECT_LT(TranslationDistance(*at_start, gt.front().T_world_body), 1e-9) << robot.name;
    EXPECT_GT(TranslationDistance(*later, *at_start), 1.0) << robot.name;
    for (const RobotDetection& d : robot.detections) {
      EXPECT_GE(d.stamp_s, true_start + offset - 1e-6) << robot.name;  // looks once it starts
      // At one of the observer's odometry samples, on its clock.
      const auto next = std::lower_bound(odom.begin(), odom.end(), d.stamp_s - 1e-6,
                                         [](const StampedPose& p, double t) { return p.stamp_s < t; });
      ASSERT_TRUE(next != odom.end() && std::abs(next->stamp_s - d.stamp_s) < 1e-6)
          << robot.name << " at " << d.stamp_s;
      const double true_s = d.stamp_s - offset;
      const RobotDataset& target = *by_name.at(d.target);
      const auto observer_pose = PoseAt(gt, true_s, 0.1);
      const auto target_pose = PoseAt(target.groundtruth, true_s, 0.1);
      ASSERT_TRUE(observer_pose.ok() && target_pose.ok()) << robot.name << " at " << d.stamp_s;
      const Pose3 T_true = observer_pose->Inverse() * *target_pose;
      EXPECT_LT((T_true.translation - d.T_observer_target.translation).norm(), 0.5) << robot.name;
      ++detections[robot.name];
    }
  }
  // reu3 sees reu1 once it starts; reu2, whose clock is off, sees reu3 later on.
  EXPECT_GT(detections["reu3"], 0);
  EXPECT_GT(detections["reu2"], 0);
}

// The odometry read at a scan's stamp is where the ground truth, moved into the odometry
// frame, says the robot was when the scan was taken, up to the odometry's drift.
TEST(SimulateTeam, FieldOdometryAtAScanStampAgreesWithTheGroundTruth) {
  Scenario s = Load("lunar_team_field.yaml");
  s.duration_s = 20.0;
  s.world.size_m = 200;
  const SimulatedTeam team = SimulateTeam(s);
  for (const RobotDataset& robot : team.dataset.robots) {
    ASSERT_TRUE(robot.T_world_odom.has_value());
    const double offset = ValueOr0(s.recording.clock_offsets_s, robot.name);
    double driven_m = 0.0;
    Eigen::Vector3d last = robot.groundtruth.front().T_world_body.translation;
    for (double stamp : robot.scan_stamps) {
      const auto odom = PoseAt(robot.odometry, stamp, 0.1);
      const auto truth = PoseAt(robot.groundtruth, stamp - offset, 0.1);
      ASSERT_TRUE(odom.ok()) << odom.status().ToString();
      ASSERT_TRUE(truth.ok()) << truth.status().ToString();
      driven_m += (truth->translation - last).norm();
      last = truth->translation;
      const Pose3 truth_in_odom = robot.T_world_odom->Inverse() * *truth;
      EXPECT_LE(TranslationDistance(*odom, truth_in_odom), 0.025 * driven_m + 0.01)
          << robot.name << " at " << stamp << " after " << driven_m << " m";
    }
    EXPECT_GT(driven_m, 10.0) << robot.name;
  }
}

// groundtruth: false writes no ground truth of any kind; the field recording is the same
// for any thread count, and its scans are the idealised recording's (taken at the nominal
// times, from the same random streams).
TEST(RunSimulation, FieldRecordingWithoutGroundTruth) {
  const cmap::testing::ScratchDir scratch("cmap_sim_field");
  const fs::path& dir = scratch.path();
  Scenario field = Load("lunar_team_field.yaml"), ideal = Load("lunar_team.yaml");
  for (Scenario* s : {&field, &ideal}) {
    s->duration_s = 1.0;
    s->world.size_m = 200;
  }
  field.recording.groundtruth = false;
  RunInto(field, dir / "one", 1);
  RunInto(field, dir / "two", 2);
  RunInto(ideal, dir / "ideal", 2);
  ExpectSameFiles(dir / "one", dir / "two");
  EXPECT_FALSE(fs::exists(dir / "one/groundtruth_elevation.tif"));
  auto dataset = ReadDataset((dir / "one").string());
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  EXPECT_FALSE(dataset->reference_box.has_value());
  EXPECT_TRUE(dataset->groundtruth_elevation.empty());
  for (const RobotDataset& robot : dataset->robots) {
    EXPECT_FALSE(fs::exists(dir / "one" / robot.name / "groundtruth.tum")) << robot.name;
    EXPECT_FALSE(robot.has_groundtruth()) << robot.name;
    EXPECT_FALSE(robot.T_world_odom.has_value()) << robot.name;
    EXPECT_EQ(robot.scan_stamps.size(), 11u) << robot.name;
    EXPECT_GT(robot.odometry.size(), 50u) << robot.name;
    for (const char* scan : {"scans/000000.pcd", "scans/000007.pcd"})
      EXPECT_TRUE(Bytes(dir / "one" / robot.name / scan) == Bytes(dir / "ideal" / robot.name / scan))
          << robot.name << " " << scan;
  }
}

}  // namespace
}  // namespace cmap::sim

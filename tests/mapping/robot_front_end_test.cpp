#include "mapping/robot_front_end.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <random>

#include "io/trajectory_interpolation.h"
#include "mapping/front_end_yaml.h"
#include "simulation/simulator.h"
#include "test_paths.h"

namespace cmap::mapping {
namespace {

namespace fs = std::filesystem;

// 25 s of lunar_team, changed by `edit`, simulated into a directory of its
// own. One per process and recording (ctest runs each test of this file as
// its own process, in parallel), removed when the process ends (scans are
// read lazily until then).
struct TempRecording {
  fs::path dir;
  Dataset dataset;
  TempRecording(const std::string& name, const std::function<void(sim::Scenario*)>& edit)
      : dir(fs::temp_directory_path() /
            ("cmap_front_end_test_" + name + "_" + std::to_string(::getpid()))) {
    auto scenario = sim::LoadScenario((cmap::testing::SourceDir() / "configs/scenarios/lunar_team.yaml").string());
    EXPECT_TRUE(scenario.ok()) << scenario.status().ToString();
    scenario->duration_s = 25.0;
    scenario->world.size_m = 200;
    edit(&*scenario);
    fs::remove_all(dir);
    sim::SimulationOptions options;
    options.out_dir = dir.string();
    options.num_threads = 2;
    EXPECT_TRUE(sim::RunSimulation(*scenario, options).ok());
    auto read = ReadDataset(dir.string());
    EXPECT_TRUE(read.ok()) << read.status().ToString();
    if (read.ok()) dataset = std::move(*read);
  }
  ~TempRecording() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

// lunar_team as shipped: REU-3 starts 20 m south of REU-1 facing it, so the
// recording holds detections from the first second on.
const Dataset& Recording() {
  static const TempRecording recording("team", [](sim::Scenario*) {});
  return recording.dataset;
}

// For team matching: in lunar_team's first 25 s no robot's submaps cover
// another's ground (no keyframe of any pair matches), so here REU-2 drives
// REU-1's loop, starting about 10 m behind it, and REU-3 stays home.
const Dataset& SharedGroundRecording() {
  static const TempRecording recording("shared_ground", [](sim::Scenario* s) {
    sim::RobotOptions& reu1 = s->robots.at(0);
    sim::RobotOptions& reu2 = s->robots.at(1);
    ASSERT_EQ(reu1.name, "reu1");
    ASSERT_EQ(reu2.name, "reu2");
    const double speed_mps = reu2.trajectory.speed_mps;
    reu2.trajectory = reu1.trajectory;
    reu2.trajectory.speed_mps = speed_mps;
    reu2.trajectory.start_angle_deg -= 15.0;  // 10.5 m of arc behind
    s->robots.resize(2);
    s->team.peers = {"reu1", "reu2"};
  });
  return recording.dataset;
}

const RobotDataset& Robot(const std::string& name, const Dataset& dataset = Recording()) {
  for (const auto& r : dataset.robots) {
    if (r.name == name) return r;
  }
  throw std::runtime_error("no robot " + name);
}

Pose3 TruthAt(const RobotDataset& robot, double stamp_s) {
  for (const auto& p : robot.groundtruth) {
    if (std::abs(p.stamp_s - stamp_s) < 1e-3) return p.T_world_body;
  }
  ADD_FAILURE() << robot.name << " has no pose at " << stamp_s;
  return {};
}

// The defaults with the shipped lidar config's guided matching window.
FrontEndOptions TestOptions() {
  FrontEndOptions options;
  options.matching.correspondences.window_radius_m = 30;
  options.matching.correspondences.prior_radius_m = 6;
  return options;
}

// A front end over the recording, not run yet.
std::unique_ptr<RobotFrontEnd> Created(const std::string& name,
                                       const FrontEndOptions& options = TestOptions(),
                                       const Dataset& dataset = Recording()) {
  auto front_end = RobotFrontEnd::Create(dataset, name, options);
  EXPECT_TRUE(front_end.ok()) << front_end.status().ToString();
  return std::move(*front_end);
}

std::unique_ptr<RobotFrontEnd> Processed(const std::string& name,
                                         const FrontEndOptions& options = TestOptions(),
                                         const Dataset& dataset = Recording()) {
  auto front_end = Created(name, options, dataset);
  EXPECT_TRUE(front_end->ProcessRecording().ok());
  return front_end;
}

TEST(RobotFrontEnd, VerticesEverySecondAtTheirOdometryPosesAndOdometryEdgesBetweenThem) {
  const auto front_end = Processed("reu1");
  const RobotDataset& robot = Robot("reu1");
  const PoseGraph& graph = front_end->subgraph().inner;
  ASSERT_EQ(graph.num_poses(), 26);  // stamps 0, 1, ..., 25
  const auto scans_per_vertex = static_cast<std::size_t>(std::lround(robot.sensor.rate_hz));
  auto odometry_at = [&](int i) -> const Pose3& {
    return robot.odometry[scans_per_vertex * static_cast<std::size_t>(i)].T_world_body;
  };
  for (int i = 0; i <= 25; ++i) {
    const Key key = MakeKey(robot.id, static_cast<std::uint64_t>(i));
    ASSERT_TRUE(graph.HasPose(key)) << KeyToString(key);
    EXPECT_LT(TranslationDistance(graph.pose(key), odometry_at(i)), 1e-9);
    EXPECT_LT(RotationAngle(graph.pose(key), odometry_at(i)), 1e-9);
  }
  int odometry_edges = 0;
  for (const auto& c : graph.constraints()) {
    if (c.kind != ConstraintKind::kOdometry) continue;
    ++odometry_edges;
    // Consecutive vertices, measured as odometry says, with a noise that
    // grows with the distance driven (never below the floor).
    const int i = static_cast<int>(KeyIndex(c.from));
    ASSERT_EQ(KeyIndex(c.to), KeyIndex(c.from) + 1);
    const Pose3 expected = odometry_at(i).Inverse() * odometry_at(i + 1);
    EXPECT_LT(TranslationDistance(c.T_from_to, expected), 1e-9);
    EXPECT_LT(RotationAngle(c.T_from_to, expected), 1e-9);
    const double sigma_m = 1.0 / std::sqrt(c.information(0, 0));
    EXPECT_GE(sigma_m, FrontEndOptions{}.odometry_min_translation_sigma_m - 1e-12);
    EXPECT_LE(sigma_m, FrontEndOptions{}.odometry_translation_sigma_per_m * 2.0);  // < 2 m between vertices
  }
  EXPECT_EQ(odometry_edges, 25);
  // About 21 m driven: submaps at 10, 15 and 20 m.
  EXPECT_EQ(front_end->num_keyframes(), 3);
  EXPECT_EQ(front_end->stats().scans_rejected, 0);
}

// Registering the scans measures each 1 s increment's rotation better than
// the wheels do (their heading drifts), on a lidar and on a stereo robot;
// the translation comes out a little worse at this scale, and heading is
// what the drift over hundreds of metres grows from. Measured, RMS per
// increment, fused against wheel: rotation 2.4 / 3.9 mrad lidar, 1.4 / 5.0
// stereo; translation 2.2 / 1.6 cm lidar, 2.3 / 1.8 stereo.
TEST(RobotFrontEnd, ScanOdometryMeasuresHeadingBetterThanWheelsAndConsistently) {
  for (const char* name : {"reu1", "reu3"}) {
    SCOPED_TRACE(name);
    const RobotDataset& robot = Robot(name);
    const std::string config = name == std::string("reu3") ? "stereo" : "lidar";
    auto options = LoadFrontEndOptions((cmap::testing::SourceDir() / "configs/mapping" / (config + ".yaml")).string());
    ASSERT_TRUE(options.ok()) << options.status().ToString();
    ASSERT_TRUE(options->scan_odometry.enabled);  // as shipped
    const auto scan = Processed(name, *options);
    options->scan_odometry.enabled = false;
    const auto wheel = Processed(name, *options);
    // RMS over the odometry edges of the translation and rotation error
    // against the true increment.
    double nees = 0.0;  // of the fused increments, against their information
    auto rms_errors = [&](const RobotFrontEnd& f) {
      double sum_m2 = 0.0, sum_rad2 = 0.0;
      int n = 0;
      nees = 0.0;
      for (const auto& c : f.subgraph().inner.constraints()) {
        if (c.kind != ConstraintKind::kOdometry) continue;
        const Pose3 truth = TruthAt(robot, static_cast<double>(KeyIndex(c.from))).Inverse() *
                            TruthAt(robot, static_cast<double>(KeyIndex(c.to)));
        sum_m2 += std::pow(TranslationDistance(c.T_from_to, truth), 2);
        sum_rad2 += std::pow(RotationAngle(c.T_from_to, truth), 2);
        const Vector6d error = LogSE3(c.T_from_to.Inverse() * truth);
        nees += error.dot(c.information * error);
        ++n;
      }
      nees /= n;
      return std::pair(std::sqrt(sum_m2 / n), std::sqrt(sum_rad2 / n));
    };
    const auto [wheel_m, wheel_rad] = rms_errors(*wheel);
    const auto [scan_m, scan_rad] = rms_errors(*scan);
    // Consistent (6 on average for 6 degrees of freedom, measured 3.4 lidar
    // and 5.4 stereo), not overconfident: information_scale 0.3 gave 17 and 14.
    EXPECT_LT(nees, 10.0);
    EXPECT_GT(nees, 1.0);
    EXPECT_LT(scan_rad, 0.85 * wheel_rad) << "wheel " << wheel_rad;
    EXPECT_LT(scan_m, 1.6 * wheel_m) << "wheel " << wheel_m;
    EXPECT_GE(scan->stats().scan_odometry_fused, 20);  // of 25 increments
    EXPECT_EQ(scan->stats().scan_odometry_fused + scan->stats().scan_odometry_refused, 25);
    // Fused information is the wheel's plus the registration's: never below the wheel's.
    for (const auto& c : scan->subgraph().inner.constraints()) {
      if (c.kind != ConstraintKind::kOdometry) continue;
      const auto& others = wheel->subgraph().inner.constraints();
      const auto w = std::find_if(others.begin(), others.end(),
                                  [&](const PoseConstraint& o) { return o.from == c.from && o.to == c.to; });
      ASSERT_NE(w, others.end());
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix6d>(c.information - w->information).eigenvalues().minCoeff(),
                -1e-6 * c.information.norm());
    }
  }
}

// Online mode without an estimate is offline mode in pieces.
TEST(RobotFrontEnd, ProcessUntilInStepsBuildsTheGraphOneCallBuilds) {
  const auto whole = Processed("reu3");
  const auto steps = Created("reu3");
  ASSERT_TRUE(steps->ProcessUntil(9.5, {}).ok());
  EXPECT_FALSE(steps->done());
  EXPECT_EQ(steps->subgraph().inner.num_poses(), 10);  // stamps 0..9
  EXPECT_EQ(steps->sightings().size(), 10u);  // one detection per second from the start
  ASSERT_TRUE(steps->ProcessUntil(17.0, {}).ok());
  ASSERT_TRUE(steps->ProcessUntil(std::numeric_limits<double>::infinity(), {}).ok());
  EXPECT_TRUE(steps->done());
  const PoseGraph& a = whole->subgraph().inner;
  const PoseGraph& b = steps->subgraph().inner;
  ASSERT_EQ(a.num_poses(), b.num_poses());
  for (const auto& [key, pose] : a.poses()) {
    ASSERT_TRUE(b.HasPose(key));
    EXPECT_LT(TranslationDistance(pose, b.pose(key)), 1e-12);
  }
  EXPECT_EQ(a.constraints().size(), b.constraints().size());
  EXPECT_EQ(whole->sightings().size(), steps->sightings().size());
  EXPECT_EQ(whole->num_keyframes(), steps->num_keyframes());
}

// The peer's offline front end goes a vertex at a time so that a stop
// request is seen (peers/peer/peer.cpp): the same graph, value for value,
// with the shipped config (scan odometry on).
TEST(RobotFrontEnd, VertexByVertexBuildsTheGraphOneCallBuilds) {
  auto options = LoadFrontEndOptions((cmap::testing::SourceDir() / "configs/mapping/lidar.yaml").string());
  ASSERT_TRUE(options.ok()) << options.status().ToString();
  const auto whole = Processed("reu1", *options);
  const auto steps = Created("reu1", *options);
  ASSERT_TRUE(steps->Plan().ok());
  while (const auto next = steps->NextVertexStamp()) ASSERT_TRUE(steps->ProcessUntil(*next, {}).ok());
  ASSERT_TRUE(steps->ProcessRecording().ok());
  const PoseGraph& a = whole->subgraph().inner;
  const PoseGraph& b = steps->subgraph().inner;
  ASSERT_EQ(a.constraints().size(), b.constraints().size());
  for (std::size_t i = 0; i < a.constraints().size(); ++i) {
    EXPECT_EQ(a.constraints()[i].from, b.constraints()[i].from) << i;
    EXPECT_EQ(a.constraints()[i].to, b.constraints()[i].to) << i;
    EXPECT_LT(TranslationDistance(a.constraints()[i].T_from_to, b.constraints()[i].T_from_to), 1e-12) << i;
  }
  for (const auto& [key, pose] : a.poses()) EXPECT_LT(TranslationDistance(pose, b.pose(key)), 1e-12);
  EXPECT_EQ(whole->stats().loop_closures, steps->stats().loop_closures);
  EXPECT_EQ(whole->sightings().size(), steps->sightings().size());
}

// Live: the recording handed over as it would arrive (odometry, scans and
// detections interleaved in stamp order, a scan only once the odometry
// reaches it, only the scans the front end wants), processed whenever a
// few seconds came in, builds the graph the offline run builds.
void ExpectLiveBuildsTheRecordingsGraph(const std::string& name, const FrontEndOptions& options) {
  SCOPED_TRACE(name);
  const auto whole = Processed(name, options);
  auto created = RobotFrontEnd::CreateLive(Recording(), name, options);
  ASSERT_TRUE(created.ok()) << created.status().ToString();
  RobotFrontEnd& live = **created;
  const RobotDataset& robot = Robot(name);
  std::size_t scan = 0, detection = 0;
  int wanted = 0;
  double processed_to = robot.odometry.front().stamp_s;
  for (const StampedPose& sample : robot.odometry) {
    ASSERT_TRUE(live.AppendOdometry(sample).ok());
    for (; scan < robot.scan_stamps.size() && robot.scan_stamps[scan] <= sample.stamp_s; ++scan) {
      if (!live.WantsScan(robot.scan_stamps[scan])) continue;
      ++wanted;
      ASSERT_TRUE(live.AppendScan(robot.scan_paths[scan], robot.scan_stamps[scan]).ok());
    }
    for (; detection < robot.detections.size() && robot.detections[detection].stamp_s <= sample.stamp_s; ++detection) {
      ASSERT_TRUE(live.AppendDetection(robot.detections[detection]).ok());
    }
    if (sample.stamp_s - processed_to >= 3.0) {
      ASSERT_TRUE(live.ProcessUntil(std::numeric_limits<double>::infinity(), {}).ok());
      processed_to = sample.stamp_s;
      EXPECT_FALSE(live.done());
    }
  }
  EXPECT_LE(live.processed_until_s(), live.newest_odometry_stamp_s());
  live.EndLive();
  ASSERT_TRUE(live.ProcessUntil(std::numeric_limits<double>::infinity(), {}).ok());
  EXPECT_TRUE(live.done());
  const PoseGraph& a = whole->subgraph().inner;
  const PoseGraph& b = live.subgraph().inner;
  EXPECT_EQ(wanted, a.num_poses());  // every scan it wanted became a vertex
  ASSERT_EQ(a.num_poses(), b.num_poses());
  for (const auto& [key, pose] : a.poses()) {
    ASSERT_TRUE(b.HasPose(key));
    EXPECT_LT(TranslationDistance(pose, b.pose(key)), 1e-9);
  }
  EXPECT_EQ(a.constraints().size(), b.constraints().size());
  EXPECT_EQ(whole->stats().loop_closures, live.stats().loop_closures);
  EXPECT_EQ(whole->num_keyframes(), live.num_keyframes());
  ASSERT_EQ(whole->sightings().size(), live.sightings().size());
  for (std::size_t i = 0; i < whole->sightings().size(); ++i) {
    EXPECT_EQ(whole->sightings()[i].observer_keyframe, live.sightings()[i].observer_keyframe);
  }
  for (std::size_t i = 0; i < a.constraints().size(); ++i) {
    EXPECT_LT(TranslationDistance(a.constraints()[i].T_from_to, b.constraints()[i].T_from_to), 1e-9) << i;
  }
}

// Both kinds of rover with their shipped front-end configs (scan odometry on).
TEST(RobotFrontEnd, LiveDataInStampOrderBuildsTheGraphTheRecordingBuilds) {
  for (const auto& [robot, config] : {std::pair{"reu1", "lidar"}, std::pair{"reu3", "stereo"}}) {
    auto options = LoadFrontEndOptions((cmap::testing::SourceDir() / "configs/mapping" / (std::string(config) + ".yaml")).string());
    ASSERT_TRUE(options.ok()) << options.status().ToString();
    ExpectLiveBuildsTheRecordingsGraph(robot, *options);
  }
}

TEST(RobotFrontEnd, LiveDataOutOfOrderOrBadIsRefusedAndChangesNothing) {
  auto created = RobotFrontEnd::CreateLive(Recording(), "reu3", TestOptions());
  ASSERT_TRUE(created.ok());
  RobotFrontEnd& live = **created;
  const RobotDataset& robot = Robot("reu3");
  ASSERT_TRUE(live.AppendOdometry(robot.odometry[0]).ok());
  ASSERT_TRUE(live.AppendOdometry(robot.odometry[1]).ok());
  EXPECT_FALSE(live.AppendOdometry(robot.odometry[0]).ok());  // backwards
  StampedPose nan = robot.odometry[2];
  nan.T_world_body.translation.x() = std::nan("");
  EXPECT_FALSE(live.AppendOdometry(nan).ok());
  EXPECT_EQ(live.newest_odometry_stamp_s(), robot.odometry[1].stamp_s);
  EXPECT_FALSE(live.AppendScan(robot.scan_paths[5], robot.odometry[1].stamp_s + 1.0).ok());  // past the odometry
  EXPECT_FALSE(live.WantsScan(robot.odometry[1].stamp_s + 1.0));
  RobotDetection other = robot.detections.front();
  other.observer = "reu1";
  EXPECT_FALSE(live.AppendDetection(other).ok());
  EXPECT_TRUE(live.SetSensorExtrinsic(robot.sensor.T_body_sensor).ok());
  ASSERT_TRUE(live.AppendScan(robot.scan_paths[0], robot.scan_stamps[0]).ok());
  EXPECT_FALSE(live.AppendScan(robot.scan_paths[0], robot.scan_stamps[0]).ok());  // the same stamp again
  ASSERT_TRUE(live.ProcessUntil(std::numeric_limits<double>::infinity(), {}).ok());
  EXPECT_EQ(live.subgraph().inner.num_poses(), 1);
  EXPECT_FALSE(live.SetSensorExtrinsic(Pose3()).ok());  // scans were read with the old one
  EXPECT_FALSE(live.done());
}

// After a round, the estimate is in the team's frame: new vertices continue
// from the newest estimated one by dead reckoning, not from odometry's frame.
TEST(RobotFrontEnd, ProcessUntilContinuesFromTheEstimate) {
  const auto whole = Processed("reu1");
  const auto online = Created("reu1");
  ASSERT_TRUE(online->ProcessUntil(12.0, {}).ok());
  const Pose3 T_team_odom(Eigen::Matrix3d(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())),
                          Eigen::Vector3d(5.0, -2.0, 0.5));
  std::map<Key, Pose3> estimate;
  for (const auto& [key, pose] : online->subgraph().inner.poses()) estimate[key] = T_team_odom * pose;
  ASSERT_TRUE(online->ProcessUntil(std::numeric_limits<double>::infinity(), estimate).ok());
  const PoseGraph& g = online->subgraph().inner;
  ASSERT_EQ(g.num_poses(), whole->subgraph().inner.num_poses());
  for (const auto& [key, pose] : whole->subgraph().inner.poses()) {
    const Pose3 expected = KeyIndex(key) <= 12 ? pose : T_team_odom * pose;
    EXPECT_LT(TranslationDistance(g.pose(key), expected), 1e-9) << KeyToString(key);
    EXPECT_LT(RotationAngle(g.pose(key), expected), 1e-9) << KeyToString(key);
  }
  // Relative measurements do not depend on the frame, and loop closures are
  // searched in dead reckoning whatever the estimate.
  const auto& offline = whole->subgraph().inner.constraints();
  ASSERT_EQ(g.constraints().size(), offline.size());
  for (std::size_t i = 0; i < offline.size(); ++i) {
    EXPECT_EQ(g.constraints()[i].from, offline[i].from) << i;
    EXPECT_LT(TranslationDistance(g.constraints()[i].T_from_to, offline[i].T_from_to), 1e-9) << i;
  }
}

// Every sighting of `observer` completed by its target's front end.
std::vector<PoseConstraint> Resolved(const RobotFrontEnd& observer,
                                     std::map<RobotId, std::unique_ptr<RobotFrontEnd>>& targets) {
  std::vector<PoseConstraint> out;
  for (const Sighting& s : observer.sightings()) {
    auto c = targets.at(s.target)->ResolveSighting(s);
    EXPECT_TRUE(c.ok()) << c.status().ToString();
    if (c.ok()) out.push_back(*c);
  }
  return out;
}

// Each robot composes its own side (the observer to its nearest vertex, the
// target from the stamp to its own): the separator between the two vertices
// agrees with the truth at their stamps within the detector's noise.
void ExpectSeparatorsNearTheTruth(const Dataset& data, const std::string& observer_name, double clock_offset_s) {
  const auto observer = Processed(observer_name, TestOptions(), data);
  std::map<RobotId, std::unique_ptr<RobotFrontEnd>> targets;
  std::map<Key, double> stamps = observer->VertexStamps();
  for (const RobotDataset& r : data.robots) {
    if (r.name == observer_name) continue;
    targets[r.id] = Processed(r.name, TestOptions(), data);
    const auto own = targets[r.id]->VertexStamps();
    stamps.insert(own.begin(), own.end());
  }
  const RobotDataset& o = Robot(observer_name, data);
  ASSERT_FALSE(o.detections.empty());
  EXPECT_EQ(observer->sightings().size(), o.detections.size());
  const std::vector<PoseConstraint> separators = Resolved(*observer, targets);
  EXPECT_EQ(separators.size(), o.detections.size());
  for (const PoseConstraint& c : separators) {
    EXPECT_EQ(c.kind, ConstraintKind::kSeparator);
    EXPECT_EQ(KeyRobot(c.from), o.id);
    const RobotDataset& target = *std::find_if(data.robots.begin(), data.robots.end(),
                                               [&](const RobotDataset& r) { return r.id == KeyRobot(c.to); });
    auto a = PoseAt(o.groundtruth, stamps.at(c.from), 0.5);
    // Only reu2's clock is off (FieldRecording); ground truth is on the true clock.
    auto b = PoseAt(target.groundtruth, stamps.at(c.to) - (target.name == "reu2" ? clock_offset_s : 0.0), 0.5);
    ASSERT_TRUE(a.ok() && b.ok());
    const Pose3 truth = a->Inverse() * *b;
    // 5 cm + 0.5 % of range, 0.02 rad per axis (4 sigma), and a clock
    // offset's worth of driving.
    EXPECT_LT(TranslationDistance(c.T_from_to, truth), 0.6 + std::abs(clock_offset_s)) << KeyToString(c.from);
    EXPECT_LT(RotationAngle(c.T_from_to, truth), 0.14);
    EXPECT_GT(c.information(0, 0), 0.0);
  }
}

TEST(RobotFrontEnd, DetectionsBecomeSeparatorsCloseToTheTruth) {
  ExpectSeparatorsNearTheTruth(Recording(), "reu3", 0.0);
}

// The recording as a field robot's would be: absolute clocks (each robot's
// own, one 40 ms off), odometry at 50 Hz read between its samples, and scan
// stamps jittered by up to 3 ms. The odometry is the 10 Hz one interpolated,
// so the vertices must land where the idealised run put them.
Dataset FieldRecording(const Dataset& ideal, double clock_offset_s) {
  Dataset d = ideal;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.003, 0.003);
  for (RobotDataset& r : d.robots) {
    const double epoch = 1.7e9 + (r.name == "reu2" ? clock_offset_s : 0.0);
    Trajectory odometry;
    for (double t = r.odometry.front().stamp_s; t <= r.odometry.back().stamp_s + 1e-9; t += 0.02) {
      odometry.push_back({epoch + t, *PoseAt(r.odometry, std::min(t, r.odometry.back().stamp_s), 1.0)});
    }
    r.odometry = std::move(odometry);
    for (double& t : r.scan_stamps) t = epoch + t + (&t == &r.scan_stamps.front() ? 0.0 : jitter(rng));
    for (StampedPose& p : r.groundtruth) p.stamp_s += 1.7e9;  // the true clock
    for (RobotDetection& det : r.detections) det.stamp_s += epoch;
  }
  return d;
}

TEST(RobotFrontEnd, AFieldRecordingGivesTheIdealisedVerticesAtItsOwnStamps) {
  const Dataset field = FieldRecording(Recording(), 0.0);
  const auto ideal = Processed("reu1");
  const auto real = Processed("reu1", TestOptions(), field);
  const auto ideal_stamps = ideal->VertexStamps(), real_stamps = real->VertexStamps();
  ASSERT_EQ(real_stamps.size(), ideal_stamps.size());
  for (const auto& [key, t] : ideal_stamps) {
    EXPECT_NEAR(real_stamps.at(key), 1.7e9 + t, 0.004) << KeyToString(key);
    // Odometry read at a jittered stamp: within 3 ms of driving.
    EXPECT_LT(TranslationDistance(real->subgraph().inner.pose(key), ideal->subgraph().inner.pose(key)), 0.01);
  }
}

TEST(RobotFrontEnd, AClockOffsetWithinTheBoundStillGivesSeparatorsNearTheTruth) {
  ExpectSeparatorsNearTheTruth(FieldRecording(Recording(), 0.04), "reu3", 0.04);
}

TEST(RobotFrontEnd, AnOdometryGapAtAVertexIsAnErrorNamingTheStamps) {
  Dataset d = Recording();
  RobotDataset& r = d.robots.front();
  std::erase_if(r.odometry, [](const StampedPose& p) { return p.stamp_s > 4.05 && p.stamp_s < 6.95; });
  auto front_end = Created(r.name, TestOptions(), d);
  const Status st = front_end->ProcessRecording();
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("4.000000"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("7.000000"), std::string::npos) << st.message();
}

TEST(RobotFrontEnd, BadSightingsAreRefusedCountedAndLeaveTheGraphAlone) {
  auto target = Processed("reu1");
  const auto observer = Processed("reu3");
  Sighting good;
  for (const Sighting& s : observer->sightings()) {
    if (s.target == target->robot()) good = s;
  }
  ASSERT_EQ(good.target, target->robot());
  const std::size_t before = target->subgraph().separators.size();
  const int skipped = target->stats().detections_skipped;
  const std::size_t reasons = target->stats().detections_skipped_by_reason.size();
  Sighting other = good;
  other.target = target->robot() + 1;
  Sighting nan = good;
  nan.T_keyframe_target.translation.x() = std::nan("");
  Sighting indefinite = good;
  indefinite.covariance(0, 0) = -1.0;
  Sighting late = good;
  late.stamp_s = 1e6;
  for (const Sighting& bad : {other, nan, indefinite, late}) {
    EXPECT_EQ(target->ResolveSighting(bad).status().code(), StatusCode::kInvalidArgument);
  }
  EXPECT_EQ(target->subgraph().separators.size(), before);
  EXPECT_EQ(target->stats().detections_skipped, skipped + 4);
  EXPECT_LE(target->stats().detections_skipped_by_reason.size(), reasons + 3);
  EXPECT_TRUE(target->ResolveSighting(good).ok());
  EXPECT_TRUE(target->ResolveSighting(good).ok());  // sent again: the same separator, once
  EXPECT_EQ(target->subgraph().separators.size(), before + 1);
}

// Team matching at the true poses (the estimate every robot would have after
// a perfect first round), with the shipped lidar config. Its gate is opened
// wide: it compares a match with that estimate, the truth here, so at the
// shipped 0.3 m it would pass only what the accuracy check below passes.
// Measured: REU-2 matches two of its three keyframes against REU-1's
// summaries, 0.25 m / 0.031 rad and 0.32 m / 0.012 rad off the truth
// (keypoints only, no ICP); REU-1 none of its three. A keyframe off by one
// submap would be 5 m off.
TEST(RobotFrontEnd, SummariesTravelAndAnotherRobotsKeyframesCanBeMatched) {
  auto options =
      LoadFrontEndOptions((cmap::testing::SourceDir() / "configs/mapping/lidar.yaml").string());
  ASSERT_TRUE(options.ok()) << options.status().ToString();
  options->team_gate_m = 100.0;
  options->team_gate_rad = 3.0;
  const Dataset& data = SharedGroundRecording();
  std::map<std::string, std::unique_ptr<RobotFrontEnd>> robots;
  std::map<Key, Pose3> truth;  // the team estimate: every robot in one frame
  for (const char* name : {"reu1", "reu2"}) {
    robots[name] = Processed(name, *options, data);
    const RobotDataset& r = Robot(name, data);
    for (int i = 0; i <= 25; ++i) truth[MakeKey(r.id, static_cast<std::uint64_t>(i))] = TruthAt(r, i);
  }
  for (const auto& [name, front_end] : robots) {
    const auto summaries = front_end->Summaries(truth);
    ASSERT_EQ(static_cast<int>(summaries.size()), front_end->num_keyframes());
    for (const auto& s : summaries) {
      EXPECT_TRUE(matching::ValidateSummary(s).ok());
      EXPECT_GT(s.num_keypoints(), 0u);
      for (const auto& [other, receiver] : robots) {
        // A robot never takes its own keyframes back as another's.
        const Status added = receiver->AddSummary(s);
        EXPECT_EQ(added.code(), other == name ? StatusCode::kInvalidArgument : StatusCode::kOk)
            << other;
      }
    }
    EXPECT_GT(front_end->stats().summary_bytes, 0u);
  }
  int matches = 0;
  for (const auto& [name, front_end] : robots) {
    for (int k = 0; k < front_end->num_keyframes(); ++k) {
      const auto c = front_end->MatchAgainstTeam(k, truth);
      if (!c) continue;
      ++matches;
      EXPECT_NE(KeyRobot(c->from), KeyRobot(c->to));
      const Pose3 expected = truth.at(c->from).Inverse() * truth.at(c->to);
      const double error_m = TranslationDistance(c->T_from_to, expected);
      const double error_rad = RotationAngle(c->T_from_to, expected);
      EXPECT_LT(error_m, 0.5) << name << " keyframe " << k << ": " << KeyToString(c->from) << "->"
                              << KeyToString(c->to);
      EXPECT_LT(error_rad, 0.06) << name << " keyframe " << k;
    }
    EXPECT_FALSE(front_end->MatchAgainstTeam(-1, truth).has_value());
    EXPECT_FALSE(front_end->MatchAgainstTeam(front_end->num_keyframes(), truth).has_value());
  }
  EXPECT_GE(matches, 1) << "no keyframe of either robot matched the other's summaries";
}

// Online, another robot's summaries can arrive while a robot is still
// mapping. Here REU-2's, placed in REU-1's dead-reckoning frame where they
// overlap REU-1's own ground, come first: REU-1 keeps every landmark of its
// own and builds the graph it builds alone, since its loop closures look
// only at its own landmarks.
TEST(RobotFrontEnd, AnotherRobotsLandmarksArrivingFirstLeaveTheOwnGraphAlone) {
  auto options =
      LoadFrontEndOptions((cmap::testing::SourceDir() / "configs/mapping/lidar.yaml").string());
  ASSERT_TRUE(options.ok()) << options.status().ToString();
  const Dataset& data = SharedGroundRecording();
  const RobotDataset& reu1 = Robot("reu1", data);
  const RobotDataset& reu2 = Robot("reu2", data);
  const Pose3 T_odom1_world = reu1.odometry.front().T_world_body * TruthAt(reu1, 0).Inverse();
  std::map<Key, Pose3> reu2_in_odom1;
  for (int i = 0; i <= 25; ++i)
    reu2_in_odom1[MakeKey(reu2.id, static_cast<std::uint64_t>(i))] = T_odom1_world * TruthAt(reu2, i);
  const auto reu2_summaries = Processed("reu2", *options, data)->Summaries(reu2_in_odom1);

  const auto alone = Processed("reu1", *options, data);
  const auto after_reu2 = Created("reu1", *options, data);
  for (const auto& s : reu2_summaries) ASSERT_TRUE(after_reu2->AddSummary(s).ok());
  const int reu2_landmarks = after_reu2->num_landmarks();
  ASSERT_GT(reu2_landmarks, 0);
  ASSERT_TRUE(after_reu2->ProcessRecording().ok());

  EXPECT_EQ(after_reu2->num_landmarks(), alone->num_landmarks() + reu2_landmarks);
  EXPECT_EQ(after_reu2->stats().loop_closures, alone->stats().loop_closures);
  const PoseGraph& a = alone->subgraph().inner;
  const PoseGraph& b = after_reu2->subgraph().inner;
  ASSERT_EQ(a.constraints().size(), b.constraints().size());
  for (std::size_t i = 0; i < a.constraints().size(); ++i) {
    EXPECT_EQ(a.constraints()[i].from, b.constraints()[i].from) << i;
    EXPECT_LT(TranslationDistance(a.constraints()[i].T_from_to, b.constraints()[i].T_from_to), 1e-9) << i;
  }
}

TEST(RobotFrontEnd, RefusesAnUnknownRobotAndInvalidOptions) {
  EXPECT_EQ(RobotFrontEnd::Create(Recording(), "reu9", {}).status().code(), StatusCode::kNotFound);
  FrontEndOptions bad;
  bad.submap_length_m = 0;
  const auto refused = RobotFrontEnd::Create(Recording(), "reu1", bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("submap_length_m"), std::string::npos);
}

}  // namespace
}  // namespace cmap::mapping

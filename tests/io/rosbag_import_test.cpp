// ImportRosbag against bags written with Debian's rosbag writer (rosbag_fixtures.h): a
// simulated recording played into a bag the way a ROS 1 robot records it, imported back and
// compared with the recording; and small hand-made bags for odd layouts and refused input.
#include "io/rosbag_import.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>

#include "io/dataset.h"
#include "simulation/simulator.h"
#include "rosbag_fixtures.h"
#include "test_paths.h"

namespace cmap {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::ImportOptionsFor;
using testing::kBagEpochS;
using testing::SmallCloud;
using testing::WriteRobotBag;
using testing::WriteSmallBag;


// ---- the simulated recording --------------------------------------------------------------

// 12 s of lunar_team, made once per process.
struct Recording {
  testing::ScratchDir scratch{"cmap_rosbag_import_test"};
  Dataset dataset;
  Recording() {
    auto scenario = sim::LoadScenario((testing::SourceDir() / "configs/scenarios/lunar_team.yaml").string());
    EXPECT_TRUE(scenario.ok()) << scenario.status().ToString();
    scenario->duration_s = 12.0;
    scenario->world.size_m = 200;
    sim::SimulationOptions options;
    options.out_dir = (scratch.path() / "sim").string();
    options.num_threads = 1;
    EXPECT_TRUE(sim::RunSimulation(*scenario, options).ok());
    auto read = ReadDataset(options.out_dir);
    EXPECT_TRUE(read.ok()) << read.status().ToString();
    if (read.ok()) dataset = std::move(*read);
  }
  const RobotDataset& Robot(const std::string& name) const {
    for (const RobotDataset& r : dataset.robots)
      if (r.name == name) return r;
    throw std::runtime_error("no robot " + name);
  }
};

const Recording& Sim() {
  static const Recording recording;
  return recording;
}

void ExpectPoseNear(const Pose3& actual, const Pose3& expected, double tolerance, const std::string& what) {
  EXPECT_LT((actual.translation - expected.translation).norm(), tolerance)
      << what << ": " << actual.translation.transpose() << " vs " << expected.translation.transpose();
  EXPECT_LT(actual.rotation.angularDistance(expected.rotation), tolerance)
      << what << ": " << actual.rotation.coeffs().transpose() << " vs " << expected.rotation.coeffs().transpose();
}

void ExpectTrajectoryNear(const Trajectory& actual, const Trajectory& expected, const std::string& what) {
  ASSERT_EQ(actual.size(), expected.size()) << what;
  for (std::size_t i = 0; i < actual.size(); ++i) {
    EXPECT_NEAR(actual[i].stamp_s, kBagEpochS + expected[i].stamp_s, 1e-6) << what << " pose " << i;
    ExpectPoseNear(actual[i].T_world_body, expected[i].T_world_body, 1e-6, what + " pose " + std::to_string(i));
  }
}

void ExpectScansEqual(const RobotDataset& actual, const RobotDataset& expected) {
  ASSERT_EQ(actual.scan_paths.size(), expected.scan_paths.size());
  for (std::size_t i = 0; i < actual.scan_paths.size(); ++i) {
    EXPECT_NEAR(actual.scan_stamps[i], kBagEpochS + expected.scan_stamps[i], 1e-6) << "scan " << i;
    auto a = ReadScan(actual.scan_paths[i]);
    auto e = ReadScan(expected.scan_paths[i]);
    ASSERT_TRUE(a.ok() && e.ok()) << a.status().ToString() << " / " << e.status().ToString();
    ASSERT_EQ(a->xyz.cols(), e->xyz.cols()) << "scan " << i;
    EXPECT_TRUE(a->xyz == e->xyz) << "scan " << i;  // float32 in, float32 out
    EXPECT_EQ(a->has_rgb(), e->has_rgb()) << "scan " << i;
    if (e->has_rgb()) {
      EXPECT_TRUE(a->rgb == e->rgb) << "scan " << i;
    }
  }
}

// Imports `name` of the simulated recording from a bag into `dir` and checks it against it.
void ExpectRoundTrip(const std::string& name, const fs::path& dir) {
  const RobotDataset& sim = Sim().Robot(name);
  ASSERT_GE(sim.scan_paths.size(), 50u);  // 12 s at 5-10 Hz: not a vacuous comparison
  ASSERT_FALSE(sim.detections.empty());
  ASSERT_TRUE(sim.has_groundtruth());
  const std::string bag = (dir / (name + ".bag")).string();
  WriteRobotBag(sim, bag);
  int progress_calls = 0;
  auto summary = ImportRosbag(bag, (dir / "data").string(), ImportOptionsFor(sim),
                              [&](const RosbagImportProgress& p) {
                                ++progress_calls;
                                EXPECT_LE(p.messages_read, p.messages_total);
                              });
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_GE(progress_calls, 20);  // every 5 %
  EXPECT_EQ(summary->T_body_sensor_source, "/tf_static");
  auto imported = ReadDataset((dir / "data").string());
  ASSERT_TRUE(imported.ok()) << imported.status().ToString();
  const RobotDataset& robot = imported->robots.back();
  EXPECT_EQ(robot.name, sim.name);
  EXPECT_EQ(robot.id, sim.id);
  EXPECT_EQ(robot.sensor.kind, sim.sensor.kind);
  EXPECT_EQ(robot.sensor.frame, sim.sensor.frame);
  EXPECT_EQ(robot.body_frame, sim.body_frame);
  EXPECT_EQ(robot.odom_frame, sim.odom_frame);
  ExpectPoseNear(robot.sensor.T_body_sensor, sim.sensor.T_body_sensor, 1e-9, "T_body_sensor");
  EXPECT_EQ(summary->T_world_odom_source, "/tf_static");
  ASSERT_TRUE(robot.T_world_odom && sim.T_world_odom);
  ExpectPoseNear(*robot.T_world_odom, *sim.T_world_odom, 1e-9, "T_world_odom");
  EXPECT_NEAR(robot.sensor.rate_hz, sim.sensor.rate_hz, 1e-3);
  ExpectScansEqual(robot, sim);
  ExpectTrajectoryNear(robot.odometry, sim.odometry, "odometry");
  ExpectTrajectoryNear(robot.groundtruth, sim.groundtruth, "groundtruth");
  ASSERT_EQ(robot.detections.size(), sim.detections.size());
  for (std::size_t i = 0; i < robot.detections.size(); ++i) {
    EXPECT_EQ(robot.detections[i].target, sim.detections[i].target);
    EXPECT_NEAR(robot.detections[i].stamp_s, kBagEpochS + sim.detections[i].stamp_s, 1e-6);
    ExpectPoseNear(robot.detections[i].T_observer_target, sim.detections[i].T_observer_target, 1e-6, "detection");
    EXPECT_LT((robot.detections[i].covariance - sim.detections[i].covariance).cwiseAbs().maxCoeff(), 1e-8);
  }
}

TEST(ImportRosbag, LidarRobotRoundTripsThroughABag) {
  testing::ScratchDir dir("cmap_rosbag_lidar");
  ExpectRoundTrip("reu1", dir.path());
}

TEST(ImportRosbag, StereoRobotRoundTripsWithColour) {
  testing::ScratchDir dir("cmap_rosbag_stereo");
  ExpectRoundTrip("reu3", dir.path());
}

TEST(ImportRosbag, AppendsToADatasetAndRefusesARobotAlreadyThere) {
  testing::ScratchDir dir("cmap_rosbag_append");
  ExpectRoundTrip("reu1", dir.path());
  ExpectRoundTrip("reu3", dir.path());
  auto both = ReadDataset((dir.path() / "data").string());
  ASSERT_TRUE(both.ok()) << both.status().ToString();
  ASSERT_EQ(both->robots.size(), 2u);
  EXPECT_EQ(both->robots[0].scan_paths.size(), Sim().Robot("reu1").scan_paths.size());
  EXPECT_EQ(both->world_frame, "world");

  RosbagImportOptions again = ImportOptionsFor(Sim().Robot("reu1"));
  auto same_name = ImportRosbag((dir.path() / "reu1.bag").string(), (dir.path() / "data").string(), again);
  EXPECT_EQ(same_name.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(same_name.status().message(), HasSubstr("already has robot 'reu1'"));
  again.robot_name = "reu9";
  again.robot_id = Sim().Robot("reu3").id;
  auto same_id = ImportRosbag((dir.path() / "reu1.bag").string(), (dir.path() / "data").string(), again);
  EXPECT_EQ(same_id.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_FALSE(fs::exists(dir.path() / "data" / "reu9"));
}

// ---- hand-made bags: odd layouts that are read, and input that is refused ---------------

RosbagImportOptions SmallOptions() {
  RosbagImportOptions o;
  o.robot_name = "rover";
  o.points_topic = "/cloud";
  o.odometry_topic = "/pose";
  return o;
}

TEST(ImportRosbag, ReadsFloat64PaddedCloudsDroppingNonFinitePoints) {
  testing::ScratchDir dir("cmap_rosbag_small");
  const std::string bag = (dir.path() / "small.bag").string();
  WriteSmallBag(bag, {0.0, 0.1, 0.2}, true);
  auto summary = ImportRosbag(bag, (dir.path() / "data").string(), SmallOptions());
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_EQ(summary->num_scans, 3);
  EXPECT_EQ(summary->nonfinite_points_dropped, 3);
  EXPECT_EQ(summary->robot_id, 1);
  auto data = ReadDataset((dir.path() / "data").string());
  ASSERT_TRUE(data.ok()) << data.status().ToString();
  const RobotDataset& rover = data->robots.at(0);
  EXPECT_EQ(data->name, "data");
  EXPECT_EQ(rover.body_frame, "rover/base_link");  // the root of /tf_static above the cloud
  EXPECT_FALSE(rover.has_groundtruth());
  ExpectPoseNear(rover.sensor.T_body_sensor, Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 1)),
                 1e-12, "T_body_sensor");
  auto scan = ReadScan(rover.scan_paths.at(2));
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  Eigen::Matrix3Xf expected(3, 3);
  expected << 1, 4, 7, 2, 5, 8, 3, 6, 9;
  EXPECT_TRUE(scan->xyz == expected) << scan->xyz;
}

TEST(ImportRosbag, UnknownTopicListsTheBagsTopics) {
  testing::ScratchDir dir("cmap_rosbag_topics");
  const std::string bag = (dir.path() / "small.bag").string();
  WriteSmallBag(bag, {0.0, 0.1}, true);
  RosbagImportOptions o = SmallOptions();
  o.points_topic = "/velodyne_points";
  auto result = ImportRosbag(bag, (dir.path() / "data").string(), o);
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("no points topic '/velodyne_points'"));
  EXPECT_THAT(result.status().message(), HasSubstr("/cloud (sensor_msgs/PointCloud2)"));
  EXPECT_THAT(result.status().message(), HasSubstr("/pose (geometry_msgs/PoseStamped)"));
  EXPECT_THAT(result.status().message(), HasSubstr("/tf_static (tf2_msgs/TFMessage)"));
  EXPECT_FALSE(fs::exists(dir.path() / "data"));
}

TEST(ImportRosbag, RefusesACloudWithoutZNamingItsFields) {
  testing::ScratchDir dir("cmap_rosbag_noz");
  const std::string bag = (dir.path() / "flat.bag").string();
  WriteSmallBag(bag, {0.0, 0.1}, true, SmallCloud::kWithoutZ);
  auto result = ImportRosbag(bag, (dir.path() / "data").string(), SmallOptions());
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("no usable 'z' (fields: x float32, y float32, intensity float32)"));
  EXPECT_FALSE(fs::exists(dir.path() / "data"));
}

TEST(ImportRosbag, RefusesStampsGoingBackNamingTopicAndStamps) {
  testing::ScratchDir dir("cmap_rosbag_stamps");
  const std::string bag = (dir.path() / "back.bag").string();
  WriteSmallBag(bag, {0.0, 0.5, 0.25}, true);
  auto result = ImportRosbag(bag, (dir.path() / "data").string(), SmallOptions());
  EXPECT_EQ(result.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("topic '/pose': message 3 has stamp 1700000000.250000000 s"));
  EXPECT_THAT(result.status().message(), HasSubstr("not after message 2's 1700000000.500000000 s"));
}

TEST(ImportRosbag, WithoutTfStaticTakesTheExtrinsicFromTheOptionsOrSaysSo) {
  testing::ScratchDir dir("cmap_rosbag_notf");
  const std::string bag = (dir.path() / "notf.bag").string();
  WriteSmallBag(bag, {0.0, 0.1}, false);
  auto refused = ImportRosbag(bag, (dir.path() / "data").string(), SmallOptions());
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(refused.status().message(), HasSubstr("--T-body-sensor"));
  RosbagImportOptions o = SmallOptions();
  o.T_body_sensor = Pose3(Eigen::Quaterniond(0, 0, 0, 1), Eigen::Vector3d(0.5, 0, 2));
  auto summary = ImportRosbag(bag, (dir.path() / "data").string(), o);
  ASSERT_TRUE(summary.ok()) << summary.status().ToString();
  EXPECT_EQ(summary->T_body_sensor_source, "options");
  auto data = ReadDataset((dir.path() / "data").string());
  ASSERT_TRUE(data.ok()) << data.status().ToString();
  ExpectPoseNear(data->robots.at(0).sensor.T_body_sensor, *o.T_body_sensor, 1e-12, "T_body_sensor");
  EXPECT_EQ(data->robots.at(0).body_frame, "rover/base_link");
}

TEST(ImportRosbag, TruncatedBagIsAnIoErrorAndLeavesNothing) {
  testing::ScratchDir dir("cmap_rosbag_truncated");
  const std::string bag = (dir.path() / "cut.bag").string();
  WriteSmallBag(bag, {0.0, 0.1, 0.2}, true);
  fs::resize_file(bag, fs::file_size(bag) / 2);
  auto result = ImportRosbag(bag, (dir.path() / "data").string(), SmallOptions());
  EXPECT_EQ(result.status().code(), StatusCode::kIoError);
  EXPECT_THAT(result.status().message(), HasSubstr("cannot be read (truncated or corrupt?)"));
  EXPECT_FALSE(fs::exists(dir.path() / "data"));
  auto missing = ImportRosbag((dir.path() / "none.bag").string(), (dir.path() / "data").string(), SmallOptions());
  EXPECT_EQ(missing.status().code(), StatusCode::kIoError);
}

}  // namespace
}  // namespace cmap

// `cmap replay` end to end: a subscriber written only against ROS 2's names and types (DDS
// topics rt/<robot>/points, rt/<robot>/odom, rt/tf_static; types pkg::msg::dds_::Type_;
// rviz2's QoS: reliable, volatile; tf_static transient local), with none of CMAP's reader
// code, receives every scan and odometry sample of a small recording with its recorded
// stamp, frames, points and pose. DDS domains 171 and 174 (one per test), loopback only;
// the replay process is stopped by its pid whatever happens.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>

#include "io/dataset.h"
#include "nav_msgsPubSubTypes.h"
#include "peers/swarm/process.h"
#include "ros2/ros2_subscriber.h"
#include "sensor_msgsPubSubTypes.h"
#include "simulation/scenario.h"
#include "simulation/simulator.h"
#include "test_paths.h"
#include "tf2_msgsPubSubTypes.h"

namespace cmap {
namespace {

namespace fs = std::filesystem;
// One domain per test: ctest runs them in parallel, and every replay writes rt/tf_static.
constexpr int kDomain = 171;
constexpr int kSimulatedDomain = 174;

// A recording of robot "rov": 6 scans at 10 Hz (scan 2 with one NaN point) and 31 odometry
// samples at 50 Hz on a UNIX clock, as cmap sim would write it.
Dataset WriteRecording(const fs::path& dir) {
  Dataset d;
  d.name = "ros2_replay";
  RobotDataset r;
  r.name = "rov";
  r.odom_frame = "rov/odom";
  r.body_frame = "rov/base_link";
  r.sensor.frame = "rov/lidar";
  r.sensor.T_body_sensor =
      Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY())), {0.3, 0, 1.2});
  const double t0 = 1700000000.0;
  for (int i = 0; i <= 30; ++i) {
    r.odometry.push_back({t0 + 0.02 * i, Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(
                                                   0.01 * i, Eigen::Vector3d::UnitZ())),
                                               Eigen::Vector3d(0.05 * i, 0.01 * i, 0.0))});
  }
  for (int i = 0; i < 6; ++i) {
    r.scan_stamps.push_back(t0 + 0.013 + 0.1 * i);
    r.scan_paths.push_back(ScanPath((dir / "rov").string(), i));
  }
  d.robots = {r};
  EXPECT_TRUE(WriteDatasetMetadata(dir.string(), d).ok());
  for (int i = 0; i < 6; ++i) {
    ScanCloud scan;
    scan.xyz = Eigen::Matrix3Xf::Random(3, 200 + 10 * i) * 20.0f;
    if (i == 2) scan.xyz(1, 7) = std::nanf("");
    EXPECT_TRUE(WriteScan(r.scan_paths[i], scan).ok());
  }
  return d;
}

// The topics of robot `robot` that `cmap replay` writes, read as ROS 2 would.
struct ReplayTopics {
  ReplayTopics(const std::string& robot, int domain) : ros(domain) {
    ros.Read<sensor_msgs::msg::PointCloud2PubSubType>(
        "rt/" + robot + "/points", "sensor_msgs::msg::dds_::PointCloud2_", false, &points);
    ros.Read<nav_msgs::msg::OdometryPubSubType>("rt/" + robot + "/odom",
                                                "nav_msgs::msg::dds_::Odometry_", false, &odom);
    ros.Read<tf2_msgs::msg::TFMessagePubSubType>("rt/tf_static", "tf2_msgs::msg::dds_::TFMessage_",
                                                 true, &tf_static);
  }
  ros2_test::Collector<sensor_msgs::msg::PointCloud2> points;
  ros2_test::Collector<nav_msgs::msg::Odometry> odom;
  ros2_test::Collector<tf2_msgs::msg::TFMessage> tf_static;
  ros2_test::Ros2Subscriber ros;  // last: its readers go before the collectors they call
};

double Seconds(const builtin_interfaces::msg::Time& t) { return t.sec() + t.nanosec() * 1e-9; }

// Runs `cmap replay` on `domain` to its end (at most 30 s); its exit code.
int RunReplay(const fs::path& data, const std::string& robot, int domain, const fs::path& log) {
  auto replay = peers::ChildProcess::Spawn(
      {cmap::testing::CmapBinary().string(), "replay", "--data", data.string(), "--robot", robot,
       "--rate", "4", "--domain", std::to_string(domain), "--loopback", "--wait-for-subscribers",
       "10"},
      log.string());
  if (!replay.ok()) return -100;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (replay->Running() && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  replay->Stop(2.0);
  return replay->ExitStatus().value_or(-99);
}

std::string ReadLog(const fs::path& log) {
  std::ifstream in(log);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(CmapReplay, ARos2SubscriberReceivesEveryScanAndOdometrySampleWithItsStamp) {
  cmap::testing::ScratchDir dir("ros2_replay");
  WriteRecording(dir.path() / "data");
  // As the replay reads it (TUM and calib text round what was written).
  const StatusOr<Dataset> recording = ReadDataset((dir.path() / "data").string());
  ASSERT_TRUE(recording.ok()) << recording.status().ToString();
  const RobotDataset& rov = recording->robots[0];
  ReplayTopics ros("rov", kDomain);
  ASSERT_EQ(RunReplay(dir.path() / "data", "rov", kDomain, dir.path() / "replay.log"), 0)
      << ReadLog(dir.path() / "replay.log");
  // The replay exits once its writers are acknowledged, which can be just
  // before the subscriber's listener has handed the last sample over.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while ((ros.points.samples().size() < rov.scan_stamps.size() || ros.odom.samples().size() < rov.odometry.size()) &&
         std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }

  const auto clouds = ros.points.samples();
  ASSERT_EQ(clouds.size(), rov.scan_stamps.size()) << ReadLog(dir.path() / "replay.log");
  for (std::size_t i = 0; i < clouds.size(); ++i) {
    SCOPED_TRACE("scan " + std::to_string(i));
    EXPECT_NEAR(Seconds(clouds[i].header().stamp()), rov.scan_stamps[i], 1e-6);
    EXPECT_EQ(clouds[i].header().frame_id(), "rov/lidar");
    const auto scan = ReadScan(rov.scan_paths[i]);
    ASSERT_TRUE(scan.ok());
    const std::uint32_t finite = i == 2 ? scan->xyz.cols() - 1 : scan->xyz.cols();
    EXPECT_EQ(clouds[i].width() * clouds[i].height(), finite);
    ASSERT_EQ(clouds[i].data().size(), std::size_t(clouds[i].row_step()) * clouds[i].height());
    float x0 = 0;
    std::memcpy(&x0, clouds[i].data().data() + clouds[i].fields()[0].offset(), 4);
    EXPECT_EQ(clouds[i].fields()[0].name(), "x");
    EXPECT_EQ(x0, scan->xyz(0, 0));
  }
  const auto odom = ros.odom.samples();
  ASSERT_EQ(odom.size(), rov.odometry.size());
  for (std::size_t i = 0; i < odom.size(); ++i) {
    EXPECT_NEAR(Seconds(odom[i].header().stamp()), rov.odometry[i].stamp_s, 1e-6);
    EXPECT_EQ(odom[i].header().frame_id(), "rov/odom");
    EXPECT_EQ(odom[i].child_frame_id(), "rov/base_link");
    EXPECT_EQ(odom[i].pose().pose().position().x(), rov.odometry[i].T_world_body.translation.x());
    EXPECT_EQ(odom[i].pose().pose().orientation().z(), rov.odometry[i].T_world_body.rotation.z());
  }
  const auto tf = ros.tf_static.samples();
  ASSERT_EQ(tf.size(), 1u);
  ASSERT_EQ(tf[0].transforms().size(), 1u);
  EXPECT_EQ(tf[0].transforms()[0].header().frame_id(), "rov/base_link");
  EXPECT_EQ(tf[0].transforms()[0].child_frame_id(), "rov/lidar");
  EXPECT_EQ(tf[0].transforms()[0].transform().translation().z(), 1.2);
  EXPECT_EQ(tf[0].transforms()[0].transform().rotation().y(),
            rov.sensor.T_body_sensor.rotation.y());
}

// Real-sized clouds (a 16-beam lidar's ~10k points, a stereo camera's coloured ones: tens
// to hundreds of kilobytes, so fragmented) from 2 s of lunar_team arrive whole.
TEST(CmapReplay, SimulatedLidarAndColouredStereoCloudsArriveWhole) {
  cmap::testing::ScratchDir dir("ros2_replay_sim");
  auto scenario = sim::LoadScenario(
      (cmap::testing::SourceDir() / "configs/scenarios/lunar_team.yaml").string());
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  scenario->duration_s = 2.0;
  sim::SimulationOptions options;
  options.out_dir = (dir.path() / "data").string();
  ASSERT_TRUE(sim::RunSimulation(*scenario, options).ok());
  const StatusOr<Dataset> recording = ReadDataset(options.out_dir);
  ASSERT_TRUE(recording.ok()) << recording.status().ToString();
  for (const char* name : {"reu1", "reu3"}) {
    SCOPED_TRACE(name);
    const RobotDataset& robot =
        *std::find_if(recording->robots.begin(), recording->robots.end(),
                      [&](const RobotDataset& r) { return r.name == name; });
    ReplayTopics ros(name, kSimulatedDomain);
    ASSERT_EQ(RunReplay(dir.path() / "data", name, kSimulatedDomain, dir.path() / "replay.log"), 0)
        << ReadLog(dir.path() / "replay.log");
    const auto clouds = ros.points.samples();
    ASSERT_EQ(clouds.size(), robot.scan_paths.size()) << ReadLog(dir.path() / "replay.log");
    for (std::size_t i = 0; i < clouds.size(); ++i) {
      const auto scan = ReadScan(robot.scan_paths[i]);
      ASSERT_TRUE(scan.ok());
      EXPECT_EQ(clouds[i].width(), scan->xyz.cols()) << "scan " << i;
      EXPECT_EQ(clouds[i].fields().size(), scan->has_rgb() ? 4u : 3u);
      EXPECT_EQ(clouds[i].data().size(), std::size_t(clouds[i].point_step()) * scan->xyz.cols());
    }
    EXPECT_EQ(ros.odom.samples().size(), robot.odometry.size());
  }
}

TEST(CmapReplay, AnUnknownRobotIsARuntimeFailure) {
  cmap::testing::ScratchDir dir("ros2_replay_unknown");
  WriteRecording(dir.path() / "data");
  EXPECT_EQ(RunReplay(dir.path() / "data", "nobody", kDomain, dir.path() / "replay.log"), 1);
  EXPECT_NE(ReadLog(dir.path() / "replay.log").find("no robot 'nobody'"), std::string::npos)
      << ReadLog(dir.path() / "replay.log");
}

}  // namespace
}  // namespace cmap

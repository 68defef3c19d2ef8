// cmap-peer --live as a process (domain 223, loopback): fed by a RobotPublisher standing in
// for the robot's drivers, with malformed messages among the good ones. Each bad message is
// counted under its reason in status.json's "live" object, the peer keeps running and takes
// the good data after it, and it stops cleanly on SIGTERM.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <thread>

#include "io/dataset.h"
#include "nav_msgsPubSubTypes.h"
#include "peers/ros2/conversions.h"
#include "peers/ros2/robot_publisher.h"
#include "peers/ros2/ros2_participant.h"
#include "peers/swarm/process.h"
#include "sensor_msgsPubSubTypes.h"
#include "test_paths.h"

namespace cmap::peers {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr int kDomain = 223;

// The team's description only: robot reu1 (id 1) with a lidar; its recording is not read live.
void WriteTeam(const fs::path& dir) {
  Dataset d;
  d.name = "live_peer";
  RobotDataset r;
  r.name = "reu1";
  r.id = 1;
  r.odom_frame = "reu1/odom";
  r.body_frame = "reu1/base_link";
  r.sensor.frame = "reu1/lidar";
  r.odometry = {{0.0, Pose3()}, {1.0, Pose3()}};
  d.robots = {r};
  ASSERT_TRUE(WriteDatasetMetadata(dir.string(), d).ok());
}

// A rover driving along x at 1 m/s between walls and boulders: enough structure for a scan.
ros2::StampedCloud Scan(double stamp_s) {
  ros2::StampedCloud c;
  c.stamp_s = stamp_s;
  c.frame_id = "reu1/lidar";
  c.cloud_in_sensor.xyz.resize(3, 3000);
  for (int i = 0; i < 3000; ++i) {
    const float a = 0.0021f * i * 3.0f;
    c.cloud_in_sensor.xyz.col(i) << 8.0f * std::cos(a) - float(stamp_s), 8.0f * std::sin(a) + 0.5f * std::sin(7.0f * a),
        -1.2f + 0.3f * std::cos(5.0f * a);
  }
  return c;
}

ros2::OdometrySample Odometry(double stamp_s) {
  return {stamp_s, "reu1/odom", "reu1/base_link", Pose3(Eigen::Quaterniond::Identity(), {stamp_s, 0.0, 0.0})};
}

// Polls `done` every 50 ms for up to `timeout_s`; its last value.
bool Eventually(const std::function<bool()>& done, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done() && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return done();
}

json LiveStatus(const fs::path& out) {
  std::ifstream in(out / "status.json");
  const json j = json::parse(in, nullptr, false);
  return j.is_discarded() || !j.contains("live") ? json() : j["live"];
}

TEST(LivePeer, CountsMalformedMessagesByReasonAndKeepsTakingTheGoodOnes) {
  cmap::testing::ScratchDir dir("live_peer");
  WriteTeam(dir.path() / "team");
  const fs::path config = dir.path() / "reu1.yaml", out = dir.path() / "out";
  std::ofstream(config) << "robot: {id: 1, name: reu1}\n"
                        << "data: {front_end: " << (cmap::testing::SourceDir() / "configs/mapping/lidar.yaml").string()
                        << "}\nloop: {startup_wait_s: 0}\nmap: {enabled: false}\n"
                        << "live: {enabled: true, end_after_s: 30, wait_for_data_s: 60}\n";
  auto peer = ChildProcess::Spawn({(cmap::testing::CmapBinary().parent_path() / "cmap-peer").string(), "--config",
                                   config.string(), "--data", (dir.path() / "team").string(), "--out", out.string(),
                                   "--domain", std::to_string(kDomain), "--loopback"},
                                  (dir.path() / "peer.log").string());
  ASSERT_TRUE(peer.ok()) << peer.status().ToString();
  auto drivers = ros2::RobotPublisher::Create("reu1", {kDomain, true});
  ASSERT_TRUE(drivers.ok()) << drivers.status().ToString();
  ASSERT_TRUE((*drivers)->WaitForSubscribers(1, 30.0)) << "the live peer never subscribed";
  auto raw = ros2::Ros2Participant::Create("raw", {kDomain, true});
  ASSERT_TRUE(raw.ok());
  auto bad_points = (*raw)->CreateWriter<sensor_msgs::msg::PointCloud2PubSubType>(ros2::PointsTopic("reu1"), ros2::kSensorQos);
  auto bad_odom = (*raw)->CreateWriter<nav_msgs::msg::OdometryPubSubType>(ros2::OdomTopic("reu1"), ros2::kSensorQos);
  ASSERT_TRUE(bad_points.ok() && bad_odom.ok());
  ASSERT_TRUE(ros2::WaitForReaders({*bad_points, *bad_odom}, 1, 30.0));
  const auto drive = [&](double from_s, double to_s) {
    for (double t = from_s; t < to_s + 1e-9; t += 0.1) {
      ASSERT_TRUE((*drivers)->PublishOdometry(Odometry(t)).ok());
      ASSERT_TRUE((*drivers)->PublishCloud(Scan(t)).ok());
      ASSERT_TRUE((*drivers)->Flush(10.0));
    }
  };
  drive(0.0, 2.0);
  sensor_msgs::msg::PointCloud2 torn = ros2::ToRos2(Scan(2.05));
  torn.row_step(torn.row_step() + 4);
  ASSERT_TRUE((*bad_points)->write(&torn));
  nav_msgs::msg::Odometry nan = ros2::ToRos2(Odometry(2.05));
  nan.pose().pose().position().y(std::nan(""));
  ASSERT_TRUE((*bad_odom)->write(&nan));
  ASSERT_TRUE(ros2::WaitForAcknowledgments({*bad_points, *bad_odom}, 10.0));
  drive(2.1, 4.0);
  ASSERT_TRUE(Eventually(
      [&] {
        const json live = LiveStatus(out);
        // Until the last good sample is counted too: status.json is written
        // as the peer goes, and the rejections come in before the tail.
        return !live.is_null() && live.value("clouds_used", 0) >= 4 &&
               live["rejected_by_reason"].value("points/data_length_mismatch", 0) == 1 &&
               live["rejected_by_reason"].value("odom/non_finite_pose", 0) == 1 &&
               live.value("odometry", 0) >= 41 && live.value("clouds_received", 0) >= 41;
      },
      60.0))
      << LiveStatus(out).dump();
  EXPECT_TRUE(peer->Running()) << "the peer must survive what it refused";
  const json live = LiveStatus(out);
  EXPECT_EQ(live.value("rejected", 0), 2) << live.dump();
  EXPECT_EQ(live.value("odometry", 0), 41) << "every good sample, the ones after the bad too";
  EXPECT_EQ(live.value("clouds_received", 0), 41);
  EXPECT_EQ(peer->Stop(20.0), 0) << "a clean stop on SIGTERM";
  std::ifstream log(dir.path() / "peer.log");
  const std::string text((std::istreambuf_iterator<char>(log)), {});
  EXPECT_THAT(text, ::testing::HasSubstr("points message refused: data_length_mismatch"));
}

}  // namespace
}  // namespace cmap::peers

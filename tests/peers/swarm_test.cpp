// `cmap swarm`'s launcher end to end: three cmap-peer processes over DDS
// (loopback, own domain) on blocks world split into three robots converge
// to the centralised optimum, and every process exits 0 after SIGTERM; and
// three peers playing a short simulated recording through their front ends,
// offline, online and live (fed by cmap replay's ROS 2 topics, domains 215-216,
// and read back by a subscriber on ROS 2's names: path, map -> odom, map cloud).
#include "peers/swarm/launcher.h"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <thread>
#include <filesystem>
#include <fstream>

#include "nav_msgsPubSubTypes.h"
#include "peer_team.h"
#include "ros2/ros2_subscriber.h"
#include "security/keystore.h"
#include "sensor_msgsPubSubTypes.h"
#include "simulation/simulator.h"
#include "test_paths.h"
#include "tf2_msgsPubSubTypes.h"

namespace cmap::peers {
namespace {

// Blocks world split into three robots.
SwarmScenario BlocksSplit3() {
  SwarmScenario scenario;
  scenario.name = "blocks_split3";
  scenario.g2o_file =
      cmap::testing::SharedData("multirobot_distributed_mapper/blocks_world/4robots/fullGraph.g2o").string();
  scenario.split_robots = 3;
  scenario.peers = {"robot0", "robot1", "robot2"};
  scenario.peer_config_dir = (cmap::testing::SourceDir() / "configs/peers").string();
  scenario.timeout_s = 45;
  return scenario;
}

SwarmOptions SwarmIn(const std::string& name, int domain) {
  SwarmOptions options;
  options.peer_binary = (testing::BinaryDir() / "bin" / "cmap-peer").string();
  options.out_dir = (testing::BinaryDir() / "test_peers" / name).string();
  options.domain_id = domain;
  return options;
}

TEST(Swarm, ThreePeersConvergeToTheCentralisedOptimum) {
  const SwarmScenario scenario = BlocksSplit3();
  auto result = RunSwarm(scenario, SwarmIn("swarm_three", 160));
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  SCOPED_TRACE(SwarmResultToTable(*result));
  EXPECT_TRUE(result->converged) << result->message;
  EXPECT_LE(result->relative_gap, 1e-4) << "final " << result->final_chi2 << " centralised "
                                        << result->centralised_chi2;
  EXPECT_GE(result->relative_gap, -1e-9) << "below the optimum: the evaluation is wrong";
  ASSERT_EQ(result->robots.size(), 3u);
  for (const RobotReport& r : result->robots) {
    EXPECT_EQ(r.exit_status, 0) << r.name;
    EXPECT_EQ(r.termination, "CONVERGED") << r.name;
    EXPECT_GT(r.bytes_sent, 0u) << r.name;
    EXPECT_GT(r.topics.at("cmap/peer_status").samples_sent, 0u) << r.name;
    EXPECT_EQ(r.samples_rejected, 0u) << r.name;
    EXPECT_FALSE(r.ate_m.has_value());
  }
  const std::string json = SwarmResultToJson(*result);
  for (const char* key : {"\"converged\"", "\"seconds\"", "\"rounds\"", "\"final_chi2\"",
                          "\"centralised_chi2\"", "\"relative_gap\"", "\"ate_m\"", "\"bytes_sent\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
}

// DDS Security changes who may talk, not what is said: the secured team's
// estimates are the open team's, and every peer ran with the keystore.
TEST(Swarm, ASecuredTeamConvergesToTheOpenTeamsResult) {
  const SwarmScenario scenario = BlocksSplit3();
  const SwarmOptions open_options = SwarmIn("swarm_open", 195);
  // A folder of this run's own, so the launcher makes the keystore afresh.
  const cmap::testing::ScratchDir scratch("cmap_swarm_secure");
  SwarmOptions secure_options = SwarmIn("swarm_secure", 194);
  secure_options.out_dir = scratch.path().string();
  secure_options.secure = true;
  auto open = RunSwarm(scenario, open_options);
  auto secure = RunSwarm(scenario, secure_options);
  ASSERT_TRUE(open.ok() && secure.ok()) << open.status().ToString() << secure.status().ToString();
  SCOPED_TRACE(SwarmResultToTable(*secure));
  ASSERT_TRUE(open->converged && secure->converged) << secure->message;
  EXPECT_NEAR(secure->final_chi2, open->final_chi2, 1e-6 * open->final_chi2);
  EXPECT_LE(secure->relative_gap, 1e-4);
  for (const RobotReport& r : secure->robots) {
    EXPECT_EQ(r.termination, "CONVERGED") << r.name;
    EXPECT_EQ(r.samples_rejected, 0u) << r.name;
    std::ifstream log(std::filesystem::path(secure_options.out_dir) / r.name / "peer.log");
    const std::string text((std::istreambuf_iterator<char>(log)), {});
    EXPECT_NE(text.find("DDS Security"), std::string::npos) << r.name << " did not say it ran secured";
  }
  EXPECT_TRUE(security::CheckEnclave(secure_options.out_dir + "/keystore", 2).ok());
}

// cmap sim's 25 s of lunar_team (built once per test process).
std::filesystem::path ShortRecording(const std::string& name) {
  auto sim_scenario = sim::LoadScenario((cmap::testing::SourceDir() / "configs/scenarios/lunar_team.yaml").string());
  EXPECT_TRUE(sim_scenario.ok()) << sim_scenario.status().ToString();
  sim_scenario->duration_s = 25.0;
  sim_scenario->world.size_m = 200;
  const auto recording = testing::BinaryDir() / "test_peers" / name / "dataset";
  std::filesystem::remove_all(recording);
  sim::SimulationOptions sim_options;
  sim_options.out_dir = recording.string();
  sim_options.num_threads = 2;
  EXPECT_TRUE(sim::RunSimulation(*sim_scenario, sim_options).ok());
  return recording;
}

// A connected rover's team ATE against its own odometry's ATE (dead
// reckoning from the true start, result.ate_odometry_m) on the short
// recording. Measured in all three tests below: REU-1 0.034 m against
// 0.213 m (0.159), REU-3 0.033 against 0.262 (0.125); relative gaps
// 7.8e-6 to 1.9e-5.
constexpr double kAteRatio = 0.3;

// One cmap-peer per rover on the short recording, offline (playback_rate
// < 0: the configs') or played back online; checks what both modes promise.
void RunRecordingTeam(const std::string& name, int domain, double playback_rate, double epoch_s,
                      std::vector<Fault> faults = {}) {
  const auto recording = ShortRecording(name);
  auto scenario = LoadSwarmScenario((cmap::testing::SourceDir() / "configs/scenarios/lunar_team.yaml").string());
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  scenario->peer_config_dir = (cmap::testing::SourceDir() / "configs/peers").string();
  SwarmOptions options;
  options.peer_binary = (testing::BinaryDir() / "bin" / "cmap-peer").string();
  options.data_override = recording.string();
  options.out_dir = (testing::BinaryDir() / "test_peers" / name / "out").string();
  options.domain_id = domain;
  options.timeout_s = 120;
  options.playback_rate = playback_rate;
  options.online_epoch_s = epoch_s;
  options.faults = std::move(faults);
  auto result = RunSwarm(*scenario, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  SCOPED_TRACE(SwarmResultToTable(*result));
  EXPECT_TRUE(result->converged) << result->message;
  EXPECT_LE(result->relative_gap, 1e-4)
      << "final " << result->final_chi2 << " centralised " << result->centralised_chi2;
  EXPECT_GE(result->relative_gap, -1e-9) << "below the optimum: the evaluation is wrong";
  ASSERT_EQ(result->robots.size(), 3u);
  int found = 0, connected = 0;
  for (const RobotReport& r : result->robots) {
    EXPECT_EQ(r.exit_status, 0) << r.name;
    // One vertex a second, stamps 0..25; online, the agent started with the first.
    EXPECT_EQ(r.poses, 26) << r.name;
    ASSERT_TRUE(r.ate_odometry_m && r.distance_m) << r.name;
    EXPECT_GT(*r.distance_m, 15.0) << r.name;
    found += r.separators_found;
    // In 25 s REU-2 meets nobody: no separator, no place in the team's frame,
    // so no team ATE (and it must not spoil the others' alignment).
    EXPECT_EQ(r.ate_m.has_value(), r.separators > 0) << r.name;
    if (!r.ate_m) continue;
    ++connected;
    EXPECT_LT(*r.ate_m, kAteRatio * *r.ate_odometry_m)
        << r.name << ": ATE " << *r.ate_m << " m, odometry " << *r.ate_odometry_m << " m";
  }
  EXPECT_GE(connected, 2) << "REU-3 sees REU-1 from the start";
  EXPECT_GT(found, 0) << "detections must become separators";
  const std::string json = SwarmResultToJson(*result);
  for (const char* key : {"\"ate_odometry_m\"", "\"distance_m\"", "\"separators_found\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
}

// The demo's path: each peer runs its front end over the recording, team
// matching, two rounds.
TEST(Swarm, RecordingPeersRunTheirFrontEndsAndConverge) {
  RunRecordingTeam("swarm_recording", 166, -1.0, -1.0);
}

// Online mode: the recording played at 5x real time, a round every 5 s of
// it, detections published as they are played.
TEST(Swarm, RecordingPeersPlayedOnlineGrowTheirGraphsAndConverge) {
  RunRecordingTeam("swarm_online", 167, 5.0, 5.0);
}

// A peer killed while it plays comes back from its state and plays on from
// where it had got to (26 vertices in the end, not the 0-12 s it had).
TEST(Swarm, AnOnlinePeerKilledMidRecordingPlaysOnAfterItsRestart) {
  RunRecordingTeam("swarm_online_restart", 168, 2.0, 5.0,
                   {{Fault::Kind::kKill, "reu1", 6.0, 0.0, 0, {}}, {Fault::Kind::kRestart, "reu1", 8.0, 0.0, 0, {}}});
}

// SIGTERM while the front end still runs over the recording (before the
// peer joins the domain) stops the peer at the next vertex, cleanly, not
// after the whole recording (minutes for a long drive). The short
// recording's front end takes about a second; the signal comes as it starts.
TEST(Swarm, APeerStoppedDuringItsFrontEndExitsThereCleanly) {
  const auto recording = ShortRecording("swarm_stop_front_end");
  const cmap::testing::ScratchDir scratch("cmap_swarm_stop_front_end");
  const auto& out = scratch.path();
  const std::string log = (out / "peer.log").string();
  auto child = ChildProcess::Spawn({(testing::BinaryDir() / "bin" / "cmap-peer").string(), "--config",
                                    (cmap::testing::SourceDir() / "configs/peers/reu1.yaml").string(), "--data",
                                    recording.string(), "--out", (out / "reu1").string(), "--domain", "227"},
                                   log);
  ASSERT_TRUE(child.ok()) << child.status().ToString();
  auto log_text = [&] {
    const auto read = ReadFileToString(log);
    return read.ok() ? *read : std::string();
  };
  for (int i = 0; i < 500 && log_text().find("processing the recording") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  child->Signal(SIGTERM);
  for (int i = 0; i < 100 && child->Running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(child->Stop(1.0), 0);
  const std::string text = log_text();
  EXPECT_NE(text.find("stopped while the front end processed the recording"), std::string::npos) << text;
  EXPECT_EQ(text.find("front end: 26 vertices"), std::string::npos) << "the front end ran to its end: " << text;
}

// Live (issue 17): each robot's recording published on its ROS 2 topics by
// a `cmap replay` at 2x real time, each peer fed by them (--live), against
// the offline team on the same data. Every robot's team ATE, as a share of
// its odometry's, within 2 percentage points of the offline run's.
TEST(Swarm, LivePeersFedByReplaysMatchTheOfflineTeam) {
  const auto recording = ShortRecording("swarm_live");
  auto scenario = LoadSwarmScenario((cmap::testing::SourceDir() / "configs/scenarios/lunar_team.yaml").string());
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  scenario->peer_config_dir = (cmap::testing::SourceDir() / "configs/peers").string();
  // The live team also shows itself to ROS 2 (--ros2): read with ROS 2's names alone.
  ros2_test::Collector<nav_msgs::msg::Path> path;
  ros2_test::Collector<tf2_msgs::msg::TFMessage> tf;
  ros2_test::Collector<sensor_msgs::msg::PointCloud2> map_cloud;
  ros2_test::Ros2Subscriber ros(216);
  ros.Read<nav_msgs::msg::PathPubSubType>("rt/reu1/path", "nav_msgs::msg::dds_::Path_", false, &path);
  ros.Read<tf2_msgs::msg::TFMessagePubSubType>("rt/tf", "tf2_msgs::msg::dds_::TFMessage_", false, &tf);
  ros.Read<sensor_msgs::msg::PointCloud2PubSubType>("rt/reu1/map_cloud", "sensor_msgs::msg::dds_::PointCloud2_",
                                                    true, &map_cloud);
  const auto run = [&](const std::string& out, int domain, bool live) {
    SwarmOptions options;
    options.peer_binary = (testing::BinaryDir() / "bin" / "cmap-peer").string();
    options.replay_binary = (testing::BinaryDir() / "bin" / "cmap").string();
    options.data_override = recording.string();
    options.out_dir = (testing::BinaryDir() / "test_peers" / "swarm_live" / out).string();
    options.domain_id = domain;
    options.timeout_s = 180;
    options.live = live;
    options.ros2_outputs = live;
    options.live_rate = 2.0;
    options.online_epoch_s = 5.0;
    return RunSwarm(*scenario, options);
  };
  auto offline = run("offline", 215, false);
  ASSERT_TRUE(offline.ok()) << offline.status().ToString();
  auto live = run("live", 216, true);
  ASSERT_TRUE(live.ok()) << live.status().ToString();
  SCOPED_TRACE(SwarmResultToTable(*offline));
  SCOPED_TRACE(SwarmResultToTable(*live));
  EXPECT_TRUE(live->converged) << live->message;
  EXPECT_LE(live->relative_gap, 1e-4);
  ASSERT_EQ(live->robots.size(), offline->robots.size());
  int compared = 0;
  for (std::size_t i = 0; i < live->robots.size(); ++i) {
    const RobotReport& l = live->robots[i];
    const RobotReport& o = offline->robots[i];
    ASSERT_EQ(l.name, o.name);
    EXPECT_EQ(l.exit_status, 0) << l.name;
    EXPECT_TRUE(l.live) << l.name << ": no live counters in its status";
    EXPECT_GT(l.scans_used, 20) << l.name;  // about one a second of the 25
    EXPECT_EQ(l.live_rejected, 0) << l.name << ": the replay sends nothing malformed";
    // Its map chunks, from the live scans, as full as the recording's (the same scans but
    // for the odd cloud a busy reader loses).
    EXPECT_NEAR(double(l.chunk_bytes_sent), double(o.chunk_bytes_sent), 0.1 * double(o.chunk_bytes_sent)) << l.name;
    // Keyframes are chosen on arrival, so a busy front end loses none; the
    // keep-last sensor topics may still lose a cloud to a slow reader.
    EXPECT_NEAR(l.poses, o.poses, 1) << l.name;
    EXPECT_EQ(l.ate_m.has_value(), o.ate_m.has_value()) << l.name;
    if (!l.ate_m || !o.ate_m || !o.ate_odometry_m) continue;
    ++compared;
    EXPECT_NEAR(*l.ate_m / *o.ate_odometry_m, *o.ate_m / *o.ate_odometry_m, 0.02)
        << l.name << ": live ATE " << *l.ate_m << " m, offline " << *o.ate_m << " m, odometry " << *o.ate_odometry_m;
  }
  EXPECT_GE(compared, 2) << "REU-3 sees REU-1 from the start";
  // REU-1's path, its map -> odom transform, and the team map it built.
  ASSERT_FALSE(path.samples().empty());
  EXPECT_EQ(path.samples().back().header().frame_id(), "map");
  EXPECT_NEAR(static_cast<int>(path.samples().back().poses().size()), live->robots[0].poses, 1);
  bool map_to_odom = false;
  for (const tf2_msgs::msg::TFMessage& m : tf.samples()) {
    for (const auto& t : m.transforms()) map_to_odom |= t.header().frame_id() == "map" && t.child_frame_id() == "reu1/odom";
  }
  EXPECT_TRUE(map_to_odom) << tf.samples().size() << " tf messages, none map -> reu1/odom";
  ASSERT_FALSE(map_cloud.samples().empty());
  EXPECT_EQ(map_cloud.samples().back().header().frame_id(), "map");
  EXPECT_GT(map_cloud.samples().back().width(), 100u);
}

}  // namespace
}  // namespace cmap::peers

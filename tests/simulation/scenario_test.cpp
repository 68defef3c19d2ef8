#include "simulation/scenario.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "test_paths.h"

namespace cmap::sim {
namespace {

namespace fs = std::filesystem;

constexpr const char* kMinimal = R"(name: tiny
seed: 3
duration_s: 20
world: {size_m: 100}
robots:
  - name: a
    id: 1
    sensor: {kind: lidar}
    trajectory: {type: waypoints, waypoints_m: [[-20, -20], [20, -20]]}
  - name: b
    id: 2
    sensor:
      kind: stereo
      mount: {translation_m: [0.4, 0, 0.8], rpy_deg: [0, 20, 0]}
      stereo: {width_px: 64}
    trajectory: {type: loop, radius_m: 10}
team: {name: pair, peers: [a, b]}
)";

std::string WriteTemp(const std::string& name, const std::string& text) {
  // Per process: ctest runs the tests of this file in parallel processes.
  const fs::path path = fs::temp_directory_path() /
                        ("cmap_scenario_test_" + std::to_string(::getpid()) + "_" + name + ".yaml");
  std::ofstream(path) << text;
  return path.string();
}

// Loads `kMinimal` with `from` replaced by `to` and expects an error mentioning `words`.
void ExpectError(const std::string& from, const std::string& to,
                 const std::vector<std::string>& words) {
  std::string text = kMinimal;
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  const std::string path = WriteTemp("bad", text);
  auto s = LoadScenario(path);
  ASSERT_FALSE(s.ok()) << "accepted: " << to;
  for (const auto& w : words)
    EXPECT_NE(s.status().message().find(w), std::string::npos) << s.status().message();
  EXPECT_NE(s.status().message().find(path), std::string::npos) << s.status().message();
}

// The simulation's scenarios are lunar_*.yaml; the folder also holds back-end-only swarm
// scenarios with their own schema (peers/swarm).
TEST(LoadScenario, EveryShippedSimulationScenarioLoads) {
  int loaded = 0;
  for (const auto& entry :
       fs::directory_iterator(cmap::testing::SourceDir() / "configs/scenarios")) {
    if (entry.path().filename().string().rfind("lunar_", 0) != 0) continue;
    auto s = LoadScenario(entry.path().string());
    EXPECT_TRUE(s.ok()) << s.status().ToString();
    ++loaded;
  }
  EXPECT_GE(loaded, 2);
}

TEST(LoadScenario, ReadsValuesAndKeepsDefaults) {
  auto s = LoadScenario(WriteTemp("minimal", kMinimal));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_EQ(s->name, "tiny");
  EXPECT_EQ(s->seed, 3u);
  EXPECT_DOUBLE_EQ(s->world.size_m, 100);
  EXPECT_DOUBLE_EQ(s->world.resolution_m, WorldOptions{}.resolution_m);
  ASSERT_EQ(s->robots.size(), 2u);
  EXPECT_EQ(s->robots[0].sensor.lidar.num_beams, LidarIntrinsics{}.num_beams);
  EXPECT_EQ(s->robots[0].sensor.frame, "a/lidar");
  EXPECT_EQ(s->robots[1].sensor.kind, SensorKind::kStereo);
  EXPECT_EQ(s->robots[1].sensor.stereo.width_px, 64);
  EXPECT_EQ(s->robots[1].trajectory.kind, PathKind::kLoop);
  // The stereo mount: optical z (forward) points ahead and 20 degrees down.
  const Eigen::Vector3d forward = s->robots[1].sensor.T_body_sensor.R().col(2);
  EXPECT_NEAR(forward.x(), std::cos(20 * M_PI / 180), 1e-9);
  EXPECT_NEAR(forward.z(), -std::sin(20 * M_PI / 180), 1e-9);
  EXPECT_EQ(s->team.peers, (std::vector<std::string>{"a", "b"}));
}

TEST(LoadScenario, UnknownKeysAreErrorsNamingKeyAndFile) {
  ExpectError("stereo: {width_px: 64}", "stereo: {width_pix: 64}",
              {"width_pix", "robots[1].sensor.stereo"});
  ExpectError("seed: 3", "sede: 3", {"unknown key 'sede'", ":2:"});
  ExpectError("sensor: {kind: lidar}", "sensor: {kind: lidar, stereo: {width_px: 3}}", {"stereo"});
  // A key of another trajectory type is unknown for this one.
  ExpectError("waypoints_m: [[-20, -20], [20, -20]]",
              "waypoints_m: [[-20, -20], [20, -20]], radius_m: 3", {"radius_m"});
}

TEST(LoadScenario, InvalidValuesAreErrors) {
  ExpectError("seed: 3", "seed: three", {"seed", "wrong type"});
  ExpectError("id: 2", "id: 1", {"repeats"});
  ExpectError("peers: [a, b]", "peers: [a, c]", {"'c' is not a robot"});
  ExpectError("kind: lidar", "kind: sonar", {"sonar"});
  ExpectError("type: loop", "type: spiral", {"spiral"});
  ExpectError("world: {size_m: 100}", "world: {size_m: 100, skylight: {center_m: [0, 0]}}",
              {"skylight"});
  ExpectError("[20, -20]]", "[80, -20]]", {"leaves the world"});
  ExpectError("[20, -20]]", "[20, 20]]", {"reference box"});  // the default box is at (5, 5)
  ExpectError("world: {size_m: 100}", "world: {size_m: 100, rocks: {min_diameter_m: -1}}",
              {"world.rocks"});
  EXPECT_EQ(LoadScenario("/nonexistent/scenario.yaml").status().code(), StatusCode::kNotFound);
}

// The optional recording section: every key read, an empty section is the default, and
// what it cannot mean is refused naming the key.
TEST(LoadScenario, ReadsTheRecordingSection) {
  const std::string full = std::string(kMinimal) +
                           "recording: {odometry_rate_hz: 50, scan_stamp_jitter_s: 0.003, "
                           "start_epoch_s: 1700000000, robot_start_s: {b: 7.5}, "
                           "clock_offsets_s: {a: -0.02}, groundtruth: false}\n";
  auto s = LoadScenario(WriteTemp("recording", full));
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  const RecordingOptions& r = s->recording;
  EXPECT_EQ(r.odometry_rate_hz, 50);
  EXPECT_EQ(r.scan_stamp_jitter_s, 0.003);
  EXPECT_EQ(r.start_epoch_s, 1700000000);
  EXPECT_EQ(r.robot_start_s, (std::map<std::string, double>{{"b", 7.5}}));
  EXPECT_EQ(r.clock_offsets_s, (std::map<std::string, double>{{"a", -0.02}}));
  EXPECT_FALSE(r.groundtruth);
  for (const char* empty : {"recording:\n", "recording: {}\n"}) {
    auto d = LoadScenario(WriteTemp("empty_recording", std::string(kMinimal) + empty));
    ASSERT_TRUE(d.ok()) << d.status().ToString();
    EXPECT_EQ(d->recording.odometry_rate_hz, 0);
    EXPECT_TRUE(d->recording.groundtruth);
    EXPECT_TRUE(d->recording.robot_start_s.empty());
  }
}

TEST(LoadScenario, RefusesARecordingItCannotMean) {
  const std::string team = "team: {name: pair, peers: [a, b]}";
  auto with = [&](const std::string& recording) { return team + "\nrecording: " + recording; };
  ExpectError(team, with("{odometry_hz: 50}"), {"unknown key 'odometry_hz'", "recording"});
  ExpectError(team, with("{odometry_rate_hz: -50}"), {"recording.odometry_rate_hz"});
  ExpectError(team, with("{scan_stamp_jitter_s: -0.01}"), {"recording.scan_stamp_jitter_s"});
  // At 10 Hz a jitter of half the period could put a scan's stamp before the one before it.
  ExpectError(team, with("{scan_stamp_jitter_s: 0.05}"), {"recording.scan_stamp_jitter_s", "'a'"});
  ExpectError(team, with("{robot_start_s: {c: 3}}"), {"recording.robot_start_s", "'c' is not a robot"});
  ExpectError(team, with("{robot_start_s: {a: -3}}"), {"recording.robot_start_s.a"});
  ExpectError(team, with("{clock_offsets_s: {b: soon}}"), {"recording.clock_offsets_s", "'b'"});
  ExpectError(team, with("{clock_offsets_s: [0.1]}"), {"recording.clock_offsets_s"});
  ExpectError(team, with("{groundtruth: maybe}"), {"recording.groundtruth", "wrong type"});
}

}  // namespace
}  // namespace cmap::sim

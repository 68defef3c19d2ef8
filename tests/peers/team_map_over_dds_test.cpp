// The team map over DDS end to end (issue 13): three cmap-peer processes on
// a short simulated lunar_team recording each build their keyframes' chunks,
// publish them and their trajectories, and each builds the team's map by
// itself. Each peer's map must equal the one built in this process from the
// same chunks (mapping::BuildKeyframeChunk with the peer's options) at the
// peers' final estimates (map::BuildTeamMaps, as `cmap map` builds it): all
// but a few voxel centroids of one within a voxel diagonal of a centroid of
// the other, and the voxel counts within 2 %.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "io/dataset.h"
#include "io/g2o_io.h"
#include "map/team_map.h"
#include "mapping/keyframe_chunks.h"
#include "peer_team.h"
#include "peers/peer/peer_config.h"
#include "peers/swarm/launcher.h"
#include "simulation/simulator.h"
#include "test_paths.h"

namespace cmap::peers {
namespace {

namespace fs = std::filesystem;

// The voxel centroids of a binary PLY written by map::WriteCloudPly.
Eigen::Matrix3Xf ReadPly(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  int n = -1;
  while (std::getline(in, line) && line != "end_header") {
    if (line.rfind("element vertex ", 0) == 0) n = std::stoi(line.substr(15));
  }
  EXPECT_GE(n, 0) << path;
  Eigen::Matrix3Xf points(3, std::max(n, 0));
  for (int i = 0; i < n; ++i) {
    char record[15];
    in.read(record, sizeof record);
    std::memcpy(points.col(i).data(), record, 12);
  }
  EXPECT_TRUE(in.good()) << path;
  return points;
}

// For each point of `a`, the distance to its nearest point of `b` (a hash
// grid of cell `cell_m` over b, searched one cell around; infinity beyond).
std::vector<double> NearestDistances(const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xf& b, double cell_m) {
  auto cell = [cell_m](const Eigen::Vector3f& p) {
    const Eigen::Vector3i c = (p.cast<double>() / cell_m).array().floor().cast<int>();
    return (static_cast<std::int64_t>(c.x()) * 73856093) ^ (static_cast<std::int64_t>(c.y()) * 19349663) ^
           (static_cast<std::int64_t>(c.z()) * 83492791);
  };
  std::unordered_multimap<std::int64_t, int> grid;
  for (int i = 0; i < b.cols(); ++i) grid.emplace(cell(b.col(i)), i);
  std::vector<double> nearest(static_cast<std::size_t>(a.cols()), std::numeric_limits<double>::infinity());
  for (int i = 0; i < a.cols(); ++i) {
    double& best = nearest[static_cast<std::size_t>(i)];
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const Eigen::Vector3f q = a.col(i) + Eigen::Vector3f(dx, dy, dz) * static_cast<float>(cell_m);
          const auto [lo, hi] = grid.equal_range(cell(q));
          for (auto it = lo; it != hi; ++it) best = std::min<double>(best, (b.col(it->second) - a.col(i)).norm());
        }
  }
  return nearest;
}

// How many points of `a` are farther than `limit_m` from every point of `b`.
long BeyondCount(const Eigen::Matrix3Xf& a, const Eigen::Matrix3Xf& b, double cell_m, double limit_m) {
  const std::vector<double> d = NearestDistances(a, b, cell_m);
  return std::count_if(d.begin(), d.end(), [limit_m](double x) { return x > limit_m; });
}

// cmap sim's 25 s of lunar_team, as swarm_test.cpp simulates it.
fs::path ShortRecording(const fs::path& dir) {
  auto scenario = sim::LoadScenario((cmap::testing::SourceDir() / "configs/scenarios/lunar_team.yaml").string());
  EXPECT_TRUE(scenario.ok()) << scenario.status().ToString();
  scenario->duration_s = 25.0;
  scenario->world.size_m = 200;
  const fs::path recording = dir / "dataset";
  fs::remove_all(recording);
  sim::SimulationOptions options;
  options.out_dir = recording.string();
  options.num_threads = 2;
  EXPECT_TRUE(sim::RunSimulation(*scenario, options).ok());
  return recording;
}

// The in-process map of `robots` at the peers' estimates, with `peer`'s options.
map::MapAtPoses InProcessMap(const Dataset& dataset, const std::set<RobotId>& robots,
                             const std::map<Key, Pose3>& estimate, const PeerConfig& peer) {
  mapping::KeyframeChunkOptions chunk_options;
  chunk_options.window_s = peer.front_end.keyframe_period_s;
  chunk_options.scan_stride = peer.map.scan_stride;
  chunk_options.chunk.voxel_size_m = peer.map.voxel_size_m;
  std::vector<map::MapChunk> chunks;
  map::PoseSet poses{"peers", {}};
  for (const RobotDataset& r : dataset.robots) {
    if (!robots.count(r.id)) continue;
    for (const auto& [key, pose] : estimate) {
      if (KeyRobot(key) != r.id) continue;
      auto chunk = mapping::BuildKeyframeChunk(r, key, static_cast<double>(KeyIndex(key)) * peer.front_end.keyframe_period_s, chunk_options);
      if (!chunk.ok()) continue;
      chunks.push_back(std::move(*chunk));
      poses.T_world_keyframe[key] = pose;
    }
  }
  map::TeamMapOptions options;
  options.voxels.voxel_size_m = peer.map.voxel_size_m;
  options.elevation.cell_size_m = peer.map.elevation_cell_size_m;
  auto maps = map::BuildTeamMaps(std::move(chunks), std::span(&poses, 1), options);
  EXPECT_TRUE(maps.ok()) << maps.status().ToString();
  return maps.ok() ? std::move(maps->maps.front()) : map::MapAtPoses{};
}

TEST(TeamMapOverDds, EachPeersMapEqualsTheInProcessMapAtTheSameEstimates) {
  const fs::path dir = testing::BinaryDir() / "test_peers" / "team_map_over_dds";
  const fs::path recording = ShortRecording(dir);
  auto scenario = LoadSwarmScenario((cmap::testing::SourceDir() / "configs/scenarios/lunar_team.yaml").string());
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  scenario->peer_config_dir = (cmap::testing::SourceDir() / "configs/peers").string();
  SwarmOptions options;
  options.peer_binary = (testing::BinaryDir() / "bin" / "cmap-peer").string();
  options.data_override = recording.string();
  options.out_dir = (dir / "out").string();
  options.domain_id = 157;
  options.timeout_s = 120;
  auto result = RunSwarm(*scenario, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  SCOPED_TRACE(SwarmResultToTable(*result));
  ASSERT_TRUE(result->converged) << result->message;

  // The peers' final estimates, every robot's own poses.
  std::map<Key, Pose3> estimate;
  for (const RobotReport& r : result->robots) {
    EXPECT_GT(r.chunk_bytes_sent, 0u) << r.name;
    EXPECT_GT(r.trajectory_bytes_sent, 0u) << r.name;
    EXPECT_EQ(r.samples_rejected, 0u) << r.name;
    auto g2o = ReadG2o((fs::path(options.out_dir) / r.name / "estimate.g2o").string());
    ASSERT_TRUE(g2o.ok()) << g2o.status().ToString();
    for (const auto& [key, pose] : g2o->graph.poses()) estimate[key] = pose;
  }
  auto dataset = ReadDataset(recording.string());
  ASSERT_TRUE(dataset.ok()) << dataset.status().ToString();
  int shared = 0;
  for (const RobotReport& r : result->robots) {
    SCOPED_TRACE(r.name);
    const fs::path out = fs::path(options.out_dir) / r.name;
    auto text = ReadFileToString((out / "status.json").string());
    ASSERT_TRUE(text.ok());
    const nlohmann::json status = nlohmann::json::parse(*text);
    const nlohmann::json& m = status.at("map");
    EXPECT_EQ(m.at("chunk_bytes_sent").get<std::uint64_t>(), r.chunk_bytes_sent);
    EXPECT_EQ(m.at("chunks_built").get<int>() + m.at("chunk_build_failures").get<int>(),
              m.at("own_keyframes").get<int>());
    EXPECT_EQ(m.at("rejections").size(), 0u) << m.dump();
    const auto robots = m.at("robots").get<std::set<RobotId>>();
    shared += robots.size() > 1;
    auto config = LoadPeerConfig((fs::path(scenario->peer_config_dir) / (r.name + ".yaml")).string());
    ASSERT_TRUE(config.ok()) << config.status().ToString();
    const map::MapAtPoses reference = InProcessMap(*dataset, robots, estimate, *config);
    const Eigen::Matrix3Xf cloud = ReadPly(out / "map" / "cloud.ply");
    const double voxel = config->map.voxel_size_m;
    ASSERT_GT(reference.cloud.size(), 100);
    EXPECT_NEAR(cloud.cols(), reference.cloud.size(), 0.02 * reference.cloud.size());
    // A few stray voxels are allowed, not a misplaced chunk (hundreds). With
    // attitude priors on, REU-2 (linked to nobody, two rounds) had one
    // voxel of 97 000 with nothing within 0.2 m in the other map in 2 runs
    // of 3; the cause is not pinned down (a chunk left in place after a move
    // below the voxel map's re-placement thresholds is the suspect).
    const double near = std::sqrt(3.0) * voxel;
    EXPECT_LE(BeyondCount(cloud, reference.cloud.points_in_world, voxel, near), 5);
    EXPECT_LE(BeyondCount(reference.cloud.points_in_world, cloud, voxel, near), 5);
    EXPECT_NEAR(m.at("elevation_cells").get<double>(), reference.elevation.num_observed(),
                0.02 * reference.elevation.num_observed());
    for (const char* file : {"cloud.pcd", "elevation.tif", "elevation.png"}) {
      EXPECT_TRUE(fs::exists(out / "map" / file)) << file;
    }
  }
  EXPECT_GE(shared, 2) << "REU-1 and REU-3 meet: their maps hold both";
}

}  // namespace
}  // namespace cmap::peers

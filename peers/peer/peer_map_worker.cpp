#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <filesystem>

#include "common/clock.h"
#include "map/map_io.h"
#include "peers/peer/peer_map_worker.h"

namespace cmap::peers {
namespace {

// Tells a republished chunk from a different one for the same keyframe.
std::uint64_t Fingerprint(const map::MapChunk& c) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a
  auto mix = [&h](const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  };
  mix(&c.stamp_s, sizeof c.stamp_s);
  mix(&c.voxel_size_m, sizeof c.voxel_size_m);
  mix(c.points_in_keyframe.data(), sizeof(float) * static_cast<std::size_t>(c.points_in_keyframe.size()));
  mix(c.rgb.data(), static_cast<std::size_t>(c.rgb.size()));
  return h;
}

}  // namespace

void PeerMap::Worker::Accept(map::MapChunk c) {
  const Key key = c.keyframe;
  const std::uint64_t fingerprint = Fingerprint(c);
  if (const auto it = fingerprints.find(key); it != fingerprints.end()) {
    if (it->second == fingerprint) {
      ++counters.chunks_republished;
    } else if (const auto pose = voxels.ChunkPose(key)) {
      (void)voxels.AddChunk(std::move(c), *pose);  // refused and counted by the map: kDuplicateChunk
    } else {
      rejections.Add(map::MapRejection::kDuplicateChunk);
    }
    return;
  }
  map::MapRejection reason{};
  if (!map::ValidateMapChunk(c, voxels.options().limits, &reason).ok()) {
    rejections.Add(reason);
    return;
  }
  if (static_cast<int>(pending.size()) >= options.max_pending_chunks) {
    ++pending_overflow;
    return;
  }
  fingerprints[key] = fingerprint;
  pending.emplace(key, std::move(c));
}

void PeerMap::Worker::ApplyTrajectory(MapTrajectory t) {
  if (const auto it = trajectories.find(t.robot); it != trajectories.end() && !t.NewerThan(it->second)) {
    ++counters.trajectories_stale;
    return;
  }
  for (const auto& [key, pose] : t.T_team_keyframe) {
    if (KeyRobot(key) != t.robot) {
      rejections.Add(map::MapRejection::kRobotKeyMismatch);
      return;
    }
    if (!map::ValidatePose(pose, KeyToString(key)).ok()) {
      rejections.Add(map::MapRejection::kInvalidPose);
      return;
    }
  }
  moved.insert(t.robot);
  ++counters.trajectories_applied;
  trajectories[t.robot] = std::move(t);
}

std::set<RobotId> PeerMap::Worker::RobotsInMap() const {
  std::set<RobotId> robots = {self};
  const auto own = trajectories.find(self);
  if (own == trajectories.end() || own->second.num_separators == 0) return robots;
  for (const auto& [robot, t] : trajectories) {
    if (t.num_separators > 0) robots.insert(robot);
  }
  return robots;
}

// Step 1: re-place the placed chunks of robots whose trajectory moved.
// Step 2: place each waiting chunk whose keyframe now has a pose, or refuse it
// when its robot's trajectory reaches past its keyframe without holding it.
void PeerMap::Worker::Place() {
  const std::set<RobotId> in_map = RobotsInMap();
  std::map<Key, Pose3> poses;
  for (RobotId r : moved) {
    if (!in_map.count(r)) continue;
    for (const auto& [key, pose] : trajectories.at(r).T_team_keyframe) {
      if (voxels.ChunkPose(key)) poses.emplace(key, pose);
    }
  }
  moved.clear();
  if (!poses.empty()) {
    auto summary = voxels.UpdatePoses(poses);
    if (summary.ok() && summary->moved > 0) changed_since_write = true;
  }
  const bool on_worker = std::this_thread::get_id() == thread.get_id();
  for (auto it = pending.begin(); it != pending.end();) {
    if (on_worker && stopping) return;  // Finish places the rest
    const map::MapChunk& c = it->second;
    const auto t = trajectories.find(c.robot);
    if (t == trajectories.end()) {
      ++it;
      continue;
    }
    const auto& T = t->second.T_team_keyframe;
    const auto pose = T.find(c.keyframe);
    if (pose == T.end()) {
      if (!T.empty() && KeyIndex(c.keyframe) < KeyIndex(T.rbegin()->first)) {
        rejections.Add(map::MapRejection::kUnknownKeyframe);
        fingerprints.erase(c.keyframe);
        it = pending.erase(it);
      } else {
        ++it;
      }
      continue;
    }
    if (!in_map.count(c.robot)) {
      ++it;
      continue;
    }
    const Key key = c.keyframe;
    if (voxels.AddChunk(std::move(it->second), pose->second).ok()) {
      changed_since_write = true;
    } else {
      fingerprints.erase(key);
    }
    it = pending.erase(it);
  }
}

void PeerMap::Worker::BuildOwn(Key key, double stamp_s) {
  const double wall0 = SteadySeconds(), cpu0 = ThreadCpuSeconds();
  auto chunk = mapping::BuildKeyframeChunk(*robot, key, stamp_s, chunk_options);
  counters.build_wall_s += SteadySeconds() - wall0;
  counters.build_cpu_s += ThreadCpuSeconds() - cpu0;
  if (!chunk.ok()) {
    if (counters.chunk_build_failures++ == 0) {
      spdlog::warn("no map chunk for keyframe {}: {} (later failures are only counted)",
                   KeyToString(key), chunk.status().message());
    }
    return;
  }
  ++counters.chunks_built;
  {
    std::lock_guard lock(inbox_mutex);
    built.push_back(*chunk);
  }
  Accept(std::move(*chunk));
}

// Live: the own recording grows. Under inbox_mutex (the owner reads
// `robot` only to see whether there is one).
void PeerMap::Worker::ExtendRecording(std::vector<StampedPose> odometry,
                                      std::vector<std::pair<std::string, double>> scans,
                                      std::optional<Pose3> T_body_sensor) {
  robot->odometry.insert(robot->odometry.end(), odometry.begin(), odometry.end());
  for (auto& [path, stamp] : scans) {
    robot->scan_paths.push_back(std::move(path));
    robot->scan_stamps.push_back(stamp);
  }
  if (T_body_sensor) robot->sensor.T_body_sensor = *T_body_sensor;
}

Status PeerMap::Worker::Write() {
  if (!changed_since_write || voxels.num_chunks() == 0) return Status::Ok();
  const double t0 = SteadySeconds();
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(map_dir, ec);
  if (ec) return IoError(fmt::format("cannot create {}: {}", map_dir, ec.message()));
  const fs::path dir(map_dir);
  const map::VoxelCloud cloud = voxels.Cloud();
  map::CloudFileOptions cloud_options;
  cloud_options.frame = "team";
  CMAP_RETURN_IF_ERROR(map::WriteCloudPly((dir / "cloud.ply").string(), cloud, cloud_options));
  CMAP_RETURN_IF_ERROR(map::WriteCloudPcd((dir / "cloud.pcd").string(), cloud, cloud_options));
  const std::vector<map::PlacedChunk> placed = voxels.PlacedChunks();
  CMAP_RETURN_IF_ERROR(elevation.Rebuild(placed));
  const map::ElevationGrid grid = elevation.ToGrid("team");
  if (grid.size_x() > 0 && grid.size_y() > 0) {
    CMAP_RETURN_IF_ERROR(map::WriteElevationGeoTiff((dir / "elevation.tif").string(), grid));
    CMAP_RETURN_IF_ERROR(map::WriteElevationPng((dir / "elevation.png").string(), grid));
  }
  {
    std::lock_guard lock(inbox_mutex);
    if (snapshot_requested) {
      snapshot_out = MapSnapshot{cloud, grid};
      snapshot_requested = false;
    }
  }
  changed_since_write = false;
  ++counters.writes;
  counters.elevation_cells = elevation.num_cells();
  counters.write_wall_s = SteadySeconds() - t0;
  return Status::Ok();
}

}  // namespace cmap::peers

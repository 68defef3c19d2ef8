#include "peers/peer/peer_map.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <utility>

#include "common/clock.h"
#include "io/dataset.h"
#include "map/elevation_map.h"
#include "map/map_io.h"
#include "map/voxel_map.h"
#include "mapping/keyframe_chunks.h"

namespace cmap::peers {
namespace {

constexpr const char* kPendingOverflow = "pending_overflow";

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

bool PeerMapOptions::IsValid(std::string* why) const {
  auto fail = [why](std::string m) {
    if (why) *why = std::move(m);
    return false;
  };
  if (!(voxel_size_m >= 0.02 && voxel_size_m <= 2.0)) return fail(fmt::format("map.voxel_size_m {} not in [0.02, 2]", voxel_size_m));
  if (scan_stride < 1 || scan_stride > 100) return fail(fmt::format("map.scan_stride {} not in 1..100", scan_stride));
  if (!(elevation_cell_size_m >= 0.02 && elevation_cell_size_m <= 10.0)) {
    return fail(fmt::format("map.elevation_cell_size_m {} not in [0.02, 10]", elevation_cell_size_m));
  }
  if (max_pending_chunks < 0) return fail("map.max_pending_chunks must be >= 0");
  return true;
}

std::int64_t PeerMapStats::rejected() const {
  std::int64_t n = 0;
  for (const auto& [reason, count] : rejections) n += count;
  return n;
}

struct PeerMap::Worker {
  Worker(const PeerMapOptions& o, RobotId self, double period_s, std::string dir, map::VoxelMap v,
         map::ElevationMap e)
      : options(o), self(self), keyframe_period_s(period_s), map_dir(std::move(dir)),
        voxels(std::move(v)), elevation(std::move(e)) {}

  void Run();
  // One pass over what was queued: true when there was anything to do.
  bool Pass(bool build);
  void Accept(map::MapChunk chunk);
  void ApplyTrajectory(MapTrajectory t);
  void Place();
  void BuildOwn(Key key);
  Status Write();
  std::set<RobotId> RobotsInMap() const;
  void PublishStats();

  // Set by Create, then read-only.
  PeerMapOptions options;
  RobotId self;
  double keyframe_period_s;
  std::string map_dir;
  std::optional<RobotDataset> robot;  // the recording's robot `self`; none: no own chunks
  mapping::KeyframeChunkOptions chunk_options;

  // What the owner hands over and takes back, guarded by inbox_mutex.
  mutable std::mutex inbox_mutex;
  std::condition_variable wake;
  std::vector<Key> to_build;
  std::set<Key> handed_over;
  std::vector<map::MapChunk> inbox_chunks;
  std::vector<MapTrajectory> inbox_trajectories;
  std::vector<map::MapChunk> built;  // to publish
  bool write_requested = false;
  bool stop = false;
  bool busy = false;  // the worker holds a batch it has not finished
  PeerMapStats snapshot;

  // The worker thread's own (the Finish caller's once it is joined).
  map::VoxelMap voxels;
  map::ElevationMap elevation;
  std::map<Key, map::MapChunk> pending;          // accepted, not placed yet
  std::map<Key, std::uint64_t> fingerprints;     // every accepted chunk
  std::map<RobotId, MapTrajectory> trajectories;  // the newest per robot
  std::set<RobotId> moved;                        // trajectories changed since the last Place
  map::RejectionCounts rejections;                // refusals before a chunk reaches the voxel map
  std::int64_t pending_overflow = 0;
  PeerMapStats counters;
  bool changed_since_write = false;
  std::thread thread;
};

StatusOr<std::unique_ptr<PeerMap>> PeerMap::Create(const PeerMapOptions& options, RobotId self,
                                                   const std::string& dataset_dir,
                                                   double keyframe_period_s, std::string map_dir) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument(why);
  map::VoxelMapOptions voxel_options;
  voxel_options.voxel_size_m = options.voxel_size_m;
  auto voxels = map::VoxelMap::Create(voxel_options);
  if (!voxels.ok()) return voxels.status();
  map::ElevationMapOptions elevation_options;
  elevation_options.cell_size_m = options.elevation_cell_size_m;
  auto elevation = map::ElevationMap::Create(elevation_options);
  if (!elevation.ok()) return elevation.status();
  auto worker = std::make_unique<Worker>(options, self, keyframe_period_s, std::move(map_dir),
                                         std::move(*voxels), std::move(*elevation));
  worker->chunk_options.window_s = keyframe_period_s;
  worker->chunk_options.scan_stride = options.scan_stride;
  worker->chunk_options.chunk.voxel_size_m = options.voxel_size_m;
  if (!worker->chunk_options.IsValid(&why)) return InvalidArgument("map: " + why);
  if (!dataset_dir.empty()) {
    auto dataset = ReadDataset(dataset_dir);
    if (!dataset.ok()) return dataset.status();
    for (RobotDataset& r : dataset->robots) {
      if (r.id == self) worker->robot = std::move(r);
    }
    if (!worker->robot) return NotFound(fmt::format("{} holds no robot {}", dataset_dir, self));
  }
  Worker* w = worker.get();
  worker->thread = std::thread([w] { w->Run(); });
  return std::unique_ptr<PeerMap>(new PeerMap(std::move(worker)));
}

PeerMap::PeerMap(std::unique_ptr<Worker> worker) : worker_(std::move(worker)) {}

PeerMap::~PeerMap() {
  {
    std::lock_guard lock(worker_->inbox_mutex);
    worker_->stop = true;
  }
  worker_->wake.notify_all();
  if (worker_->thread.joinable()) worker_->thread.join();
}

void PeerMap::AddOwnKeyframes(const std::vector<Key>& keyframes) {
  std::lock_guard lock(worker_->inbox_mutex);
  if (!worker_->robot) return;
  for (Key k : keyframes) {
    if (KeyRobot(k) != worker_->self || !worker_->handed_over.insert(k).second) continue;
    worker_->to_build.push_back(k);
    ++worker_->snapshot.own_keyframes;
  }
  worker_->wake.notify_all();
}

std::vector<map::MapChunk> PeerMap::TakeBuiltChunks() {
  std::lock_guard lock(worker_->inbox_mutex);
  return std::exchange(worker_->built, {});
}

void PeerMap::AddChunk(map::MapChunk chunk) {
  if (chunk.robot == worker_->self) return;
  std::lock_guard lock(worker_->inbox_mutex);
  worker_->inbox_chunks.push_back(std::move(chunk));
  worker_->wake.notify_all();
}

void PeerMap::AddTrajectory(MapTrajectory trajectory) {
  std::lock_guard lock(worker_->inbox_mutex);
  worker_->inbox_trajectories.push_back(std::move(trajectory));
  worker_->wake.notify_all();
}

void PeerMap::RequestWrite() {
  std::lock_guard lock(worker_->inbox_mutex);
  worker_->write_requested = true;
  worker_->wake.notify_all();
}

PeerMapStats PeerMap::stats() const {
  std::lock_guard lock(worker_->inbox_mutex);
  return worker_->snapshot;
}

Status PeerMap::Finish() {
  Worker& w = *worker_;
  {
    std::lock_guard lock(w.inbox_mutex);
    if (w.stop) return Status::Ok();
    w.stop = true;
  }
  w.wake.notify_all();
  if (w.thread.joinable()) w.thread.join();
  // Own chunks not built by now are not built: the run is over.
  while (w.Pass(/*build=*/false)) {
  }
  Status s = w.Write();
  w.PublishStats();
  return s;
}

bool PeerMap::WaitIdle(double timeout_s) {
  const double end = SteadySeconds() + timeout_s;
  while (SteadySeconds() < end) {
    {
      std::lock_guard lock(worker_->inbox_mutex);
      const Worker& w = *worker_;
      if (!w.busy && w.to_build.empty() && w.inbox_chunks.empty() && w.inbox_trajectories.empty() &&
          !w.write_requested) {
        return true;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

// The worker runs niced: the run loop's consensus answers first.
void PeerMap::Worker::Run() {
  (void)setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 19);
  while (true) {
    {
      std::unique_lock lock(inbox_mutex);
      wake.wait_for(lock, std::chrono::milliseconds(100), [this] {
        return stop || !to_build.empty() || !inbox_chunks.empty() || !inbox_trajectories.empty() ||
               write_requested;
      });
      if (stop) return;
    }
    Pass(/*build=*/true);
  }
}

bool PeerMap::Worker::Pass(bool build) {
  std::vector<map::MapChunk> chunks;
  std::vector<MapTrajectory> trajectories_in;
  std::optional<Key> to_build_now;
  bool write = false;
  {
    std::lock_guard lock(inbox_mutex);
    chunks = std::exchange(inbox_chunks, {});
    trajectories_in = std::exchange(inbox_trajectories, {});
    if (build && !to_build.empty()) {
      to_build_now = to_build.front();
      to_build.erase(to_build.begin());
    }
    write = std::exchange(write_requested, false);
    busy = !chunks.empty() || !trajectories_in.empty() || to_build_now || write;
  }
  if (!busy) return false;
  counters.chunks_received += static_cast<int>(chunks.size());
  for (map::MapChunk& c : chunks) Accept(std::move(c));
  for (MapTrajectory& t : trajectories_in) ApplyTrajectory(std::move(t));
  if (to_build_now) BuildOwn(*to_build_now);
  Place();
  if (write) {
    if (Status s = Write(); !s.ok()) spdlog::warn("team map not written: {}", s.message());
  }
  PublishStats();
  return true;
}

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
  for (auto it = pending.begin(); it != pending.end();) {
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

void PeerMap::Worker::BuildOwn(Key key) {
  const double wall0 = SteadySeconds(), cpu0 = ThreadCpuSeconds();
  auto chunk = mapping::BuildKeyframeChunk(*robot, key, keyframe_period_s, chunk_options);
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
  changed_since_write = false;
  ++counters.writes;
  counters.elevation_cells = elevation.num_cells();
  counters.write_wall_s = SteadySeconds() - t0;
  return Status::Ok();
}

void PeerMap::Worker::PublishStats() {
  PeerMapStats s = counters;
  s.chunks_pending = static_cast<int>(pending.size());
  s.chunks_placed = voxels.num_chunks();
  s.voxels = voxels.num_voxels();
  const std::set<RobotId> in_map = RobotsInMap();
  s.robots_in_map.assign(in_map.begin(), in_map.end());
  for (int i = 0; i < map::kNumMapRejections; ++i) {
    const auto reason = static_cast<map::MapRejection>(i);
    const std::int64_t n = rejections[reason] + voxels.rejections()[reason];
    if (n > 0) s.rejections[map::MapRejectionName(reason)] = n;
  }
  if (pending_overflow > 0) s.rejections[kPendingOverflow] = pending_overflow;
  std::lock_guard lock(inbox_mutex);
  s.own_keyframes = snapshot.own_keyframes;  // counted by the owner's thread
  snapshot = std::move(s);
  busy = false;
}

}  // namespace cmap::peers

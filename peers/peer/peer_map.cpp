#include "peers/peer/peer_map.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>
#include <utility>

#include "common/clock.h"
#include "peers/peer/peer_map_worker.h"

namespace cmap::peers {
namespace {

constexpr const char* kPendingOverflow = "pending_overflow";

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

StatusOr<std::unique_ptr<PeerMap>> PeerMap::Create(const PeerMapOptions& options, RobotId self,
                                                   const std::string& dataset_dir,
                                                   double keyframe_period_s, std::string map_dir,
                                                   bool live) {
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
    if (live) {  // what was recorded is not what arrives
      worker->robot = WithoutRecording(std::move(*worker->robot));
      worker->chunk_options.scan_stride = 1;  // the live intake keeps only every scan_stride-th
    }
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
  worker_->stopping = true;
  worker_->wake.notify_all();
  if (worker_->thread.joinable()) worker_->thread.join();
}

void PeerMap::AddOwnKeyframes(const std::map<Key, double>& keyframes) {
  std::lock_guard lock(worker_->inbox_mutex);
  if (!worker_->robot) return;
  for (const auto& [k, stamp_s] : keyframes) {
    if (KeyRobot(k) != worker_->self || !worker_->handed_over.insert(k).second) continue;
    worker_->to_build.emplace_back(k, stamp_s);
    ++worker_->snapshot.own_keyframes;
  }
  worker_->wake.notify_all();
}

void PeerMap::AddOwnRecording(std::vector<StampedPose> odometry, std::vector<std::pair<std::string, double>> scans,
                              std::optional<Pose3> T_body_sensor) {
  std::lock_guard lock(worker_->inbox_mutex);
  Worker& w = *worker_;
  w.inbox_odometry.insert(w.inbox_odometry.end(), odometry.begin(), odometry.end());
  w.inbox_scans.insert(w.inbox_scans.end(), scans.begin(), scans.end());
  if (T_body_sensor) w.inbox_extrinsic = T_body_sensor;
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

void PeerMap::RequestSnapshot() {
  std::lock_guard lock(worker_->inbox_mutex);
  worker_->snapshot_requested = true;
}

std::optional<MapSnapshot> PeerMap::TakeSnapshot() {
  std::lock_guard lock(worker_->inbox_mutex);
  return std::exchange(worker_->snapshot_out, std::nullopt);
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
  w.stopping = true;
  // A write it is in the middle of finishes at the caller's priority, not
  // at nice 19 (best effort: raising it may need CAP_SYS_NICE).
  if (w.tid != 0) (void)setpriority(PRIO_PROCESS, static_cast<id_t>(w.tid.load()), 0);
  w.wake.notify_all();
  if (w.thread.joinable()) w.thread.join();
  // Own chunks not built by now are not built: the run is over.
  while (w.Pass(/*build=*/false)) {
  }
  w.Place();  // what the worker left when it was told to stop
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

// The worker builds the own chunks at the process's priority (the peer is
// busy until they are published, and at nice 19 the other processes of a
// loaded machine starved it of its few CPU seconds for tens of seconds),
// then runs niced: the run loop's consensus answers first.
void PeerMap::Worker::Run() {
  tid = static_cast<long>(::syscall(SYS_gettid));
  bool niced = false;
  while (true) {
    if (!niced && !OwnChunksAwaited()) {
      (void)setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 19);
      niced = true;
    }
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

bool PeerMap::Worker::OwnChunksAwaited() const {
  std::lock_guard lock(inbox_mutex);
  return robot && (snapshot.own_keyframes == 0 || !to_build.empty());
}

bool PeerMap::Worker::Pass(bool build) {
  std::vector<map::MapChunk> chunks;
  std::vector<MapTrajectory> trajectories_in;
  std::optional<std::pair<Key, double>> to_build_now;
  bool write = false, more_to_build = false;
  {
    std::lock_guard lock(inbox_mutex);
    chunks = std::exchange(inbox_chunks, {});
    trajectories_in = std::exchange(inbox_trajectories, {});
    if (robot) {  // read before the keyframes handed over after them are built
      ExtendRecording(std::exchange(inbox_odometry, {}), std::exchange(inbox_scans, {}),
                      std::exchange(inbox_extrinsic, std::nullopt));
    }
    if (build && !to_build.empty()) {
      to_build_now = to_build.front();
      to_build.erase(to_build.begin());
    }
    more_to_build = build && !to_build.empty();
    // Own chunks first: a write rebuilds the elevation map of everything
    // placed, which on a loaded machine delays the chunks the team waits for
    // (the peer is busy until they are published), and would be redone.
    write = write_requested && to_build.empty() && !to_build_now;
    if (write) write_requested = false;
    busy = !chunks.empty() || !trajectories_in.empty() || to_build_now || write;
  }
  if (!busy) return false;
  counters.chunks_received += static_cast<int>(chunks.size());
  for (map::MapChunk& c : chunks) Accept(std::move(c));
  for (MapTrajectory& t : trajectories_in) ApplyTrajectory(std::move(t));
  if (to_build_now) BuildOwn(to_build_now->first, to_build_now->second);
  // Own chunks first: the peer is busy until they are all published, and
  // placing the team's chunks costs more than building them.
  if (!more_to_build) Place();
  if (write && !stopping) {
    if (Status s = Write(); !s.ok()) spdlog::warn("team map not written: {}", s.message());
  }
  PublishStats();
  return true;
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

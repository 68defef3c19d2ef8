// PeerMap's worker (peer_map.h): the state only the worker thread touches
// while it runs, and the queues it shares with the owner. Internal to
// peers/peer: peer_map.cpp runs it (threading, queues, counters),
// peer_map_worker.cpp is the map logic (accepting, placing, building, writing).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "io/dataset.h"
#include "map/elevation_map.h"
#include "map/voxel_map.h"
#include "mapping/keyframe_chunks.h"
#include "peers/peer/peer_map.h"

namespace cmap::peers {

struct PeerMap::Worker {
  Worker(const PeerMapOptions& o, RobotId self, double period_s, std::string dir, map::VoxelMap v,
         map::ElevationMap e)
      : options(o), self(self), keyframe_period_s(period_s), map_dir(std::move(dir)),
        voxels(std::move(v)), elevation(std::move(e)) {}

  void Run();
  // With a recording: no own keyframe handed over yet, or some not built.
  bool OwnChunksAwaited() const;
  // One pass over what was queued: true when there was anything to do.
  bool Pass(bool build);
  void Accept(map::MapChunk chunk);
  void ExtendRecording(std::vector<StampedPose> odometry, std::vector<std::pair<std::string, double>> scans,
                       std::optional<Pose3> T_body_sensor);
  void ApplyTrajectory(MapTrajectory t);
  void Place();
  void BuildOwn(Key key, double stamp_s);
  Status Write();
  std::set<RobotId> RobotsInMap() const;
  void PublishStats();

  // Set by Create, then read-only.
  PeerMapOptions options;
  RobotId self;
  double keyframe_period_s;
  std::string map_dir;
  // The recording's robot `self`; none: no own chunks. Live, its data grows
  // (ExtendRecording, on the worker thread under inbox_mutex).
  std::optional<RobotDataset> robot;
  mapping::KeyframeChunkOptions chunk_options;

  // What the owner hands over and takes back, guarded by inbox_mutex.
  mutable std::mutex inbox_mutex;
  std::condition_variable wake;
  std::vector<std::pair<Key, double>> to_build;  // own keyframes and their stamps
  std::set<Key> handed_over;
  std::vector<map::MapChunk> inbox_chunks;
  std::vector<MapTrajectory> inbox_trajectories;
  std::vector<StampedPose> inbox_odometry;                    // live: the own recording, growing
  std::vector<std::pair<std::string, double>> inbox_scans;
  std::optional<Pose3> inbox_extrinsic;
  std::vector<map::MapChunk> built;  // to publish
  bool write_requested = false;
  bool snapshot_requested = false;
  std::optional<MapSnapshot> snapshot_out;  // made by a write on request
  bool stop = false;
  // Set with stop: the worker thread leaves a long placement unfinished
  // (Finish goes on with it at the caller's priority).
  std::atomic<bool> stopping{false};
  std::atomic<long> tid{0};  // the worker thread's, to raise its priority in Finish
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

}  // namespace cmap::peers

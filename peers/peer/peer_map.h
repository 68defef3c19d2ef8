// PeerMap: the whole team's map as one peer builds it by itself (issue 13).
//
// Inputs, all handed over by the peer's run loop (which owns the transport):
//  - its own keyframes: with a recording, a worker thread builds each one's
//    chunk (mapping::BuildKeyframeChunk: the scans around it, every
//    scan_stride-th, merged and voxel-downsampled in the keyframe's frame)
//    and hands it back to be published once (TakeBuiltChunks);
//  - every robot's chunks (its own and those received), and every robot's
//    MapTrajectory: its newest optimised keyframe poses after a round.
// Output: a VoxelMap and an ElevationMap (src/map) of every robot that shares
// this peer's frame, written to <output>/map/ on request.
//
// Which robots: this one always; another only when both this robot and it
// have a separator (MapTrajectory::num_separators > 0): a robot linked to
// nobody has poses in a frame of its own, and its chunks would land anywhere.
// Own chunks are built before anything is placed (the peer is busy until
// they are published; placing costs more than building). A chunk is placed
// when its robot's newest trajectory holds its keyframe;
// until then it waits (a chunk and the trajectory that announces it travel on
// two topics, in no guaranteed order). When a trajectory moves keyframes, the
// voxel map re-places only the chunks that moved beyond its thresholds
// (VoxelMap::UpdatePoses); the elevation map is rebuilt from the chunks when
// the files are written (Kalman fusion cannot be undone).
//
// Refusals, each counted by a named map::MapRejection (by the voxel map
// itself once a chunk reaches it) and without effect on the maps: a chunk
// that fails map::ValidateMapChunk (its reason); a second, different chunk
// for a keyframe (kDuplicateChunk; the same chunk again, as a restarted or
// rejoined peer republishes it, is counted as republished, not refused); a
// chunk whose keyframe its robot's trajectory does not hold although the
// trajectory reaches past it (kUnknownKeyframe: a keyframe nobody
// announced); a trajectory with an invalid pose (kInvalidPose) or a key of
// another robot (kRobotKeyMismatch), refused whole. Chunks beyond
// max_pending_chunks waiting for a pose are refused as "pending_overflow".
// The transport has already refused malformed samples (conversions.h).
//
// Threading: one worker thread, started by Create; it owns the maps. It
// builds the first own chunks handed over at the process's priority (the
// peer is busy until they are published), then drops to the lowest (nice
// 19), so that map updates and writes use the CPU the run loop (consensus)
// leaves. The public methods are for
// the one thread that owns the PeerMap and only queue work or copy counters;
// they never wait for the worker's map work.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"
#include "graph/key.h"
#include "io/trajectory_io.h"
#include "map/elevation_map.h"
#include "map/map_chunk.h"
#include "map/voxel_map.h"
#include "peers/dds/samples.h"

namespace cmap::peers {

struct PeerMapOptions {
  bool enabled = true;
  // The chunks' downsampling grid and the global cloud's voxel (metres).
  double voxel_size_m = 0.2;
  // Every scan_stride-th scan of a keyframe's period goes into its chunk.
  int scan_stride = 2;
  double elevation_cell_size_m = 0.2;
  // Chunks held while no trajectory places them; more are refused.
  int max_pending_chunks = 100000;

  bool IsValid(std::string* why) const;
};

// What the map did, for status.json's "map" object. A snapshot.
struct PeerMapStats {
  int own_keyframes = 0;          // handed over to build chunks for
  int chunks_built = 0;           // own chunks built (and handed back to publish)
  int chunk_build_failures = 0;   // own keyframes without scans or points in range
  double build_cpu_s = 0.0;       // the worker's CPU time building own chunks
  double build_wall_s = 0.0;      // its wall time building them
  int chunks_received = 0;        // others' chunks handed over
  int chunks_republished = 0;     // the same chunk again (not a refusal)
  int chunks_pending = 0;         // held, waiting for a pose or for their robot to share the frame
  int chunks_placed = 0;          // in the voxel map
  int trajectories_applied = 0;
  int trajectories_stale = 0;     // older than one already applied (not a refusal)
  int voxels = 0;
  int elevation_cells = 0;        // at the last write
  int writes = 0;                 // times the files were written
  double write_wall_s = 0.0;      // the last write, elevation rebuild included
  std::vector<RobotId> robots_in_map;
  std::map<std::string, std::int64_t> rejections;  // by MapRejectionName or "pending_overflow"
  std::int64_t rejected() const;
  bool building() const { return chunks_built + chunk_build_failures < own_keyframes; }
};

// The team map at one write: the voxel cloud and the elevation grid, in the
// team's frame.
struct MapSnapshot {
  map::VoxelCloud cloud;
  map::ElevationGrid elevation;
};

class PeerMap {
 public:
  // `dataset_dir`: the recording the own chunks are built from (empty: none
  // are built, e.g. a g2o team); `robot` its robot `self`. `map_dir`: where
  // the files go (created on the first write). Fails on invalid options, an
  // unreadable dataset or a robot it does not hold.
  // `live`: the recording's robot gives only its calibration, and its data
  // arrives through AddOwnRecording (cmap-peer --live), already thinned to
  // every scan_stride-th scan (so a chunk takes all it is given).
  static StatusOr<std::unique_ptr<PeerMap>> Create(const PeerMapOptions& options, RobotId self,
                                                   const std::string& dataset_dir,
                                                   double keyframe_period_s, std::string map_dir,
                                                   bool live = false);
  ~PeerMap();  // stops the worker without a final write (see Finish)
  PeerMap(const PeerMap&) = delete;
  PeerMap& operator=(const PeerMap&) = delete;

  // Own keyframes to build chunks for, in the order given; a key already
  // handed over, or of another robot, is ignored.
  void AddOwnKeyframes(const std::map<Key, double>& keyframes);
  // Live: more of the own recording (odometry samples and scan files in
  // stamp order, and the sensor extrinsic once it is known), handed over
  // before the keyframes they hold.
  void AddOwnRecording(std::vector<StampedPose> odometry, std::vector<std::pair<std::string, double>> scans,
                       std::optional<Pose3> T_body_sensor);
  // Own chunks built since the last call, to publish.
  std::vector<map::MapChunk> TakeBuiltChunks();
  // A received chunk (chunks of `self` are ignored: it builds its own).
  void AddChunk(map::MapChunk chunk);
  // A trajectory, received or this robot's own.
  void AddTrajectory(MapTrajectory trajectory);
  // Ask the worker to write the files once it has applied what is queued
  // and built every own chunk handed over, if anything changed since the
  // last write.
  void RequestWrite();
  PeerMapStats stats() const;

  // The maps as the next write leaves them, for showing (the peer's ROS 2
  // outputs): RequestSnapshot asks for one, TakeSnapshot hands it over once
  // (nullopt until a write has made it). Copies, so only on request.
  void RequestSnapshot();
  std::optional<MapSnapshot> TakeSnapshot();

  // Stops the worker, applies everything queued on the calling thread and
  // writes the files if anything changed since the last write. For the end
  // of the run. Returns the write's error; later calls do nothing.
  Status Finish();

  // Waits until the worker has applied everything queued, built every own
  // chunk and written what was requested; false after timeout_s. For tests.
  bool WaitIdle(double timeout_s);

 private:
  struct Worker;
  explicit PeerMap(std::unique_ptr<Worker> worker);
  std::unique_ptr<Worker> worker_;
};

}  // namespace cmap::peers

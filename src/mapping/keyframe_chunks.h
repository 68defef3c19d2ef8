// A keyframe's map chunk from a robot's recording (issue 13): the scans
// recorded around the keyframe, placed in the keyframe's body frame by
// odometry and merged by map::BuildMapChunk.
//
// The front end's vertices are a few of the scans (robot_front_end.h, step
// 1) and it keeps only those, in a cache that drops them after a few metres;
// a chunk wants the scans between vertices too (at 10 Hz, nine of every
// ten), so it is built from the recording itself. Over one keyframe period
// wheel odometry is accurate to millimetres, so each scan's pose in the
// keyframe frame is the odometry increment between their stamps (read
// between odometry samples by PoseAt).
//
// Frames: T_keyframe_sensor maps the scan's sensor frame (its PCD's frame)
// into the keyframe's body frame. Reads only the recording's scans, odometry
// and calibration, never ground truth. Pure functions of their arguments and
// the files; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"
#include "graph/key.h"
#include "io/dataset.h"
#include "map/map_chunk.h"

namespace cmap::mapping {

struct KeyframeChunkOptions {
  // The scans stamped in [stamp - window_s / 2, stamp + window_s / 2) about
  // the keyframe's: with window_s = keyframe_period_s, every scan of the
  // recording lands in exactly one keyframe's chunk.
  double window_s = 1.0;
  // Every scan_stride-th scan counted from the keyframe's own (1: all).
  int scan_stride = 1;
  // A scan whose stamp falls in an odometry gap longer than this is left
  // out (as the front end's odometry_max_gap_s refuses such a vertex).
  double odometry_max_gap_s = 0.5;
  map::MapChunkOptions chunk;  // voxel size and range filter

  bool IsValid(std::string* why) const;
};

struct ScanNearKeyframe {
  int scan = 0;  // index into the recording's scans
  Pose3 T_keyframe_sensor;
};

// The index of the recording's scan stamped `stamp_s` (within 1 ms), or -1.
int ScanAtStamp(const RobotDataset& robot, double stamp_s);

// The scans around scan `keyframe_scan` (0 <= keyframe_scan < scans, checked)
// within the window and stride and with odometry at their stamps, in stamp
// order; the keyframe's own is always among them, with the sensor's
// mounting as its pose.
std::vector<ScanNearKeyframe> ScansNearKeyframe(const RobotDataset& robot, int keyframe_scan,
                                                const KeyframeChunkOptions& options);

// The chunk of vertex `keyframe` (a key of this robot) stamped `stamp_s`:
// its scans read and merged. Fails with INVALID_ARGUMENT on invalid options
// or a key of another robot, NOT_FOUND when no scan has the keyframe's stamp
// or the odometry does not reach it, the scan reader's error for an
// unreadable scan, and BuildMapChunk's when nothing is left in range.
StatusOr<map::MapChunk> BuildKeyframeChunk(const RobotDataset& robot, Key keyframe, double stamp_s,
                                           const KeyframeChunkOptions& options);

}  // namespace cmap::mapping

// Trajectory files: TUM (read and write) and KITTI pose lines (write).
//
// TUM: one pose per line, "stamp tx ty tz qx qy qz qw", stamp in seconds,
// '#' comments and blank lines ignored. KITTI: the first three rows of the
// 4x4 pose matrix, row-major, one pose per line, no stamps.
//
// Readers return an error naming the file and the 1-based line for any
// malformed line, a non-finite number, or a quaternion whose norm is not 1
// within 1e-3; nothing half-read is returned.
#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"

namespace cmap {

struct StampedPose {
  double stamp_s = 0.0;
  Pose3 T_world_body;
};
using Trajectory = std::vector<StampedPose>;

StatusOr<Trajectory> ReadTum(const std::string& path);
// Parses TUM text; `source` names it in error messages.
StatusOr<Trajectory> ParseTum(const std::string& text, const std::string& source);
Status WriteTum(const std::string& path, const Trajectory& trajectory);
Status WriteKitti(const std::string& path, const Trajectory& trajectory);

// Writes `contents` to `path` atomically: a temporary file in the same
// directory (`path`.tmp.<pid>), flushed and synced, renamed over `path`, and
// the directory synced, so after a crash `path` is the old or the new
// contents, never a torn one.
Status WriteFileAtomically(const std::string& path, const std::string& contents);
// Removes what a crashed WriteFileAtomically of `path` left: `path`.tmp.<pid>
// of any pid but this process's. Returns how many it removed.
int RemoveStaleTemporaries(const std::string& path);
StatusOr<std::string> ReadFileToString(const std::string& path);

}  // namespace cmap

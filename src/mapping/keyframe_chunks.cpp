#include "mapping/keyframe_chunks.h"

#include <fmt/format.h>

#include <algorithm>
#include <cassert>
#include <cmath>

#include "io/trajectory_interpolation.h"

namespace cmap::mapping {
namespace {

constexpr double kStampTolerance_s = 1e-3;  // a keyframe is stamped with its scan's stamp

bool InWindow(double stamp_s, double centre_s, double window_s) {
  return stamp_s >= centre_s - 0.5 * window_s && stamp_s < centre_s + 0.5 * window_s;
}

}  // namespace

bool KeyframeChunkOptions::IsValid(std::string* why) const {
  if (!(window_s > 0.0 && window_s <= 60.0)) {
    if (why) *why = fmt::format("keyframe chunk window_s {} not in (0, 60]", window_s);
    return false;
  }
  if (!(odometry_max_gap_s > 0.0)) {
    if (why) *why = fmt::format("keyframe chunk odometry_max_gap_s {} must be positive", odometry_max_gap_s);
    return false;
  }
  if (scan_stride < 1) {
    if (why) *why = fmt::format("keyframe chunk scan_stride {} must be >= 1", scan_stride);
    return false;
  }
  return chunk.IsValid(why);
}

int ScanAtStamp(const RobotDataset& robot, double stamp_s) {
  const std::vector<double>& stamps = robot.scan_stamps;
  const auto it = std::lower_bound(stamps.begin(), stamps.end(), stamp_s - kStampTolerance_s);
  if (it == stamps.end() || std::abs(*it - stamp_s) > kStampTolerance_s) return -1;
  return static_cast<int>(it - stamps.begin());
}

std::vector<ScanNearKeyframe> ScansNearKeyframe(const RobotDataset& robot, int keyframe_scan,
                                                const KeyframeChunkOptions& options) {
  const std::vector<double>& stamps = robot.scan_stamps;
  const int n = static_cast<int>(stamps.size());
  assert(keyframe_scan >= 0 && keyframe_scan < n);
  const double keyframe_s = stamps[static_cast<std::size_t>(keyframe_scan)];
  int first = keyframe_scan;
  while (first - options.scan_stride >= 0 &&
         InWindow(stamps[static_cast<std::size_t>(first - options.scan_stride)], keyframe_s, options.window_s))
    first -= options.scan_stride;
  std::vector<ScanNearKeyframe> scans;
  for (int s = first; s < n; s += options.scan_stride) {
    const double stamp_s = stamps[static_cast<std::size_t>(s)];
    if (!InWindow(stamp_s, keyframe_s, options.window_s)) break;
    if (s == keyframe_scan) {
      scans.push_back({s, robot.sensor.T_body_sensor});
      continue;
    }
    auto T_keyframe_body = RelativePose(robot.odometry, keyframe_s, stamp_s, options.odometry_max_gap_s);
    if (T_keyframe_body.ok()) scans.push_back({s, *T_keyframe_body * robot.sensor.T_body_sensor});
  }
  return scans;
}

StatusOr<map::MapChunk> BuildKeyframeChunk(const RobotDataset& robot, Key keyframe, double stamp_s,
                                           const KeyframeChunkOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument(why);
  if (KeyRobot(keyframe) != robot.id)
    return InvalidArgument(
        fmt::format("keyframe {} is not robot {}'s", KeyToString(keyframe), robot.name));
  const int scan = ScanAtStamp(robot, stamp_s);
  if (scan < 0 || scan >= static_cast<int>(robot.scan_paths.size()))
    return NotFound(fmt::format("robot {} has no scan at {} s", robot.name, stamp_s));
  const std::vector<ScanNearKeyframe> near = ScansNearKeyframe(robot, scan, options);
  std::vector<ScanCloud> clouds;
  clouds.reserve(near.size());
  for (const ScanNearKeyframe& s : near) {
    auto cloud = ReadScan(robot.scan_paths[static_cast<std::size_t>(s.scan)]);
    if (!cloud.ok()) return cloud.status();
    clouds.push_back(std::move(*cloud));
  }
  std::vector<map::ScanInKeyframe> scans;
  for (std::size_t i = 0; i < near.size(); ++i)
    scans.push_back({&clouds[i], near[i].T_keyframe_sensor});
  return map::BuildMapChunk(robot.id, keyframe, stamp_s, scans, options.chunk);
}

}  // namespace cmap::mapping

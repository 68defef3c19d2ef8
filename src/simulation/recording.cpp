#include "simulation/recording.h"

#include <fmt/format.h>

#include <cmath>

namespace cmap::sim {
namespace {

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

double ValueFor(const std::map<std::string, double>& values, const std::string& robot) {
  const auto it = values.find(robot);
  return it == values.end() ? 0.0 : it->second;
}

// The smallest sample index m with m / rate_hz >= t_s, allowing for rounding.
int FirstSampleAtOrAfter(double t_s, double rate_hz) { return int(std::ceil(t_s * rate_hz - 1e-9)); }

}  // namespace

bool RecordingOptions::IsValid(std::string* error) const {
  if (!(odometry_rate_hz >= 0 && odometry_rate_hz <= 1000))
    return Fail(error, "recording.odometry_rate_hz must be 0 (at each scan) or in (0, 1000]");
  if (!(scan_stamp_jitter_s >= 0 && scan_stamp_jitter_s < 1))
    return Fail(error, "recording.scan_stamp_jitter_s must be in [0, 1)");
  // Beyond 2^32 s a double no longer resolves the microseconds the readers match stamps to.
  if (!(start_epoch_s >= 0 && start_epoch_s < 4294967296.0))
    return Fail(error, "recording.start_epoch_s must be in [0, 2^32)");
  for (const auto& [robot, start] : robot_start_s)
    if (!(start >= 0 && start <= 7200))
      return Fail(error, fmt::format("recording.robot_start_s.{} must be in [0, 7200]", robot));
  for (const auto& [robot, offset] : clock_offsets_s)
    if (!(std::abs(offset) <= 60))
      return Fail(error, fmt::format("recording.clock_offsets_s.{} must be in [-60, 60]", robot));
  return true;
}

RobotRecording PlanRecording(const RecordingOptions& options, const std::string& robot,
                             double scan_rate_hz, double recorded_s) {
  RobotRecording r;
  r.start_s = ValueFor(options.robot_start_s, robot);
  r.epoch_s = options.start_epoch_s;
  r.offset_s = ValueFor(options.clock_offsets_s, robot);
  r.scan_rate_hz = scan_rate_hz;
  r.odometry_rate_hz = options.odometry_rate_hz > 0 ? options.odometry_rate_hz : scan_rate_hz;
  r.jitter_s = options.scan_stamp_jitter_s;
  r.num_scans = int(std::floor(recorded_s * scan_rate_hz + 1e-9)) + 1;
  // Ground truth is on the true clock and odometry on the robot's: a scan stamp lies up
  // to jitter + |offset| from the nominal time on either, so both reach that far beyond.
  const double pad_s = r.jitter_s + std::abs(r.offset_s);
  const double last_scan_s = (r.num_scans - 1) / scan_rate_hz;
  r.first_odometry = -FirstSampleAtOrAfter(pad_s, r.odometry_rate_hz);
  r.last_odometry = FirstSampleAtOrAfter(last_scan_s + pad_s, r.odometry_rate_hz);
  return r;
}

std::vector<double> ScanStamps(const RobotRecording& r, Rng& rng) {
  std::vector<double> stamps;
  stamps.reserve(r.num_scans);
  for (int k = 0; k < r.num_scans; ++k) {
    const double jitter = r.jitter_s > 0 ? rng.Uniform(-r.jitter_s, r.jitter_s) : 0.0;
    stamps.push_back(r.RobotStamp(r.TeamTime(k / r.scan_rate_hz)) + jitter);
  }
  return stamps;
}

}  // namespace cmap::sim

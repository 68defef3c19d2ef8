// How the simulator records a run: the clocks, rates and stamps of a real recording
// (the scenario's optional `recording` section, docs/DATASET.md "Scenario files").
//
// Three clocks, all in seconds:
//  * a robot's local time t: 0 when it starts driving its path;
//  * the team clock: robot_start_s + t, the same instant for every robot (what the
//    simulator uses to place robots relative to each other, e.g. for detections);
//  * what is written: the true clock, start_epoch_s + team clock, for ground truth;
//    the robot's clock, true clock + its clock offset, for everything the robot itself
//    stamps (scans, odometry, detections).
// A scan is measured at its nominal time k / sensor rate (its pose is the true one then);
// only the stamp written carries the jitter, as a driver stamping on arrival would.
// Odometry and ground truth are sampled together at the odometry rate, from `pad`
// before the start to `pad` after the last scan, so that every scan stamp lies within
// both however the jitter and the offset move it.
// The defaults are the idealised recording: every clock from 0, odometry and ground
// truth exactly at each scan, no jitter. Pure functions; thread-safe.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "simulation/random.h"

namespace cmap::sim {

struct RecordingOptions {
  double odometry_rate_hz = 0.0;     // 0: at the sensor rate, at each scan's nominal time
  double scan_stamp_jitter_s = 0.0;  // each scan stamp off nominal by uniform [-j, j]
  double start_epoch_s = 0.0;        // the true clock at team time 0 (UNIX seconds are normal)
  std::map<std::string, double> robot_start_s;    // robot name -> team time it starts; default 0
  std::map<std::string, double> clock_offsets_s;  // robot name -> its clock minus the true clock
  bool groundtruth = true;  // false: no ground truth of any kind is written

  // Ranges only; whether the names are robots and the jitter fits each sensor rate is
  // checked by Scenario::IsValid. The message names the key.
  bool IsValid(std::string* error) const;
};

// One robot's recording, resolved from RecordingOptions for its sensor rate and the
// time it records (min of duration_s and its path).
struct RobotRecording {
  double start_s = 0.0;   // team time of local 0
  double epoch_s = 0.0;   // true clock at team time 0
  double offset_s = 0.0;  // robot clock - true clock
  double scan_rate_hz = 10.0;
  double odometry_rate_hz = 10.0;  // resolved: the sensor rate when the options say 0
  double jitter_s = 0.0;
  int num_scans = 0;        // scan k at local k / scan_rate_hz, k in [0, num_scans)
  int first_odometry = 0;   // odometry sample m at local m / odometry_rate_hz,
  int last_odometry = 0;    // m in [first_odometry, last_odometry]

  double TeamTime(double local_s) const { return start_s + local_s; }
  double TrueStamp(double team_s) const { return epoch_s + team_s; }
  double RobotStamp(double team_s) const { return epoch_s + team_s + offset_s; }
};

// `recorded_s` >= 0; `scan_rate_hz` > 0; options valid.
RobotRecording PlanRecording(const RecordingOptions& options, const std::string& robot,
                             double scan_rate_hz, double recorded_s);

// The stamp of every scan on the robot's clock, jittered by draws from `rng` (none drawn
// when the jitter is 0). Strictly increasing when jitter_s < half the scan period.
std::vector<double> ScanStamps(const RobotRecording& recording, Rng& rng);

}  // namespace cmap::sim

// OUT/summary.json: what `cmap swarm --out OUT` and `cmap map --out OUT`
// record about a finished run so that `cmap report --run OUT` can find
// everything again: the dataset (for its ground truth) and, per robot, its
// estimate file and the figures only the run knows (separators, loop
// closures, bytes it sent). Every accuracy figure is recomputed by the
// report from the dataset and the estimates, so this file holds none.
//
//   {"format": "cmap-run-summary", "version": 1, "command": "swarm",
//    "dataset": "/abs/path/of/the/recording",
//    "robots": [{"name": "REU-1", "robot": 0, "estimate_tum": "REU-1/estimate.tum",
//                "keyframe_period_s": 0.5, "in_team": true, "separators": 12,
//                "loop_closures": 3, "bytes_sent": 123456}]}
//
// estimate_tum is relative to OUT; its poses are T_team_body (the team frame,
// see evaluation/team_accuracy.h) stamped KeyIndex * keyframe_period_s.
// bytes_sent is null for a run in one process (`cmap map` sends nothing).
// Pure functions plus the file system; thread-safe.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "graph/key.h"

namespace cmap::report {

inline constexpr int kRunSummaryVersion = 1;

struct RobotRunSummary {
  std::string name;
  RobotId robot = 0;
  std::string estimate_tum;        // relative to the run folder
  double keyframe_period_s = 1.0;  // > 0
  bool in_team = false;            // has a separator: aligned with the team (team_accuracy.h)
  int separators = 0;
  int loop_closures = 0;
  std::optional<std::uint64_t> bytes_sent;  // DDS bytes, all topics; none in one process
};

struct RunSummary {
  std::string command;  // "swarm" or "map"
  std::string dataset;  // absolute path of the recording, or empty (a g2o team: no ground truth)
  std::vector<RobotRunSummary> robots;
};

// Writes `summary` as above, atomically. kIoError when it cannot.
Status WriteRunSummary(const std::string& path, const RunSummary& summary);

// Reads it back. kNotFound when the file is missing (the message says which
// commands write it), kInvalidArgument naming the field for malformed JSON, a
// wrong format or version, a missing or mistyped field, a non-positive
// keyframe period, or an estimate path that is absolute or leaves the run
// folder ("..").
StatusOr<RunSummary> ReadRunSummary(const std::string& path);

}  // namespace cmap::report

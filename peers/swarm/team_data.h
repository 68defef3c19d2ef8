// The team problem a swarm runs on, as the peers will read it: a
// multi-robot g2o folder (the scenario's, or a single graph split into
// contiguous robots and written as one), plus optional ground truth.
#pragma once

#include <map>
#include <optional>
#include <string>

#include "common/status.h"
#include "io/dataset.h"
#include "io/g2o_io.h"
#include "peers/swarm/scenario.h"

namespace cmap::peers {

struct TeamData {
  std::string folder;    // what the peers get as --data
  MultiRobotGraph team;  // ReadMultiRobotFolder(folder); empty for a recording
  // A recording (the peers build their graphs from it); ground truth comes with it.
  std::optional<Dataset> recording;
  // T_world_pose of every vertex, by team key; empty without ground truth.
  std::map<Key, Pose3> ground_truth;
};

// `data_override` replaces the scenario's data: a file is a g2o_file, a
// folder with dataset.yaml a recording, any other folder a g2o_folder. A single graph is split with consensus::SplitContiguous
// into <out_dir>/data/<robot>.g2o.
StatusOr<TeamData> PrepareTeamData(const SwarmScenario& scenario, const std::string& data_override,
                                   const std::string& out_dir);

}  // namespace cmap::peers

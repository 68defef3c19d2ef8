// Evaluation of a finished swarm run. Internal to peers/swarm.
#pragma once

#include <string>
#include <vector>

#include "consensus/agent.h"
#include "peers/swarm/launcher.h"
#include "peers/swarm/team_data.h"

namespace cmap::peers {

struct PeerOutcome {
  std::string name;
  RobotId robot = 0;
  std::string out_dir;  // holds status.json and estimate.g2o
  int exit_status = 0;
};

// Fills result->robots, rounds, final_chi2 (the merged graph at the peers'
// estimates), centralised_chi2 (SolvePoseGraph on the merged graph from the
// data's initial guess) and relative_gap. Fails when a peer left no
// estimate or status, or the centralised solve fails.
Status EvaluateSwarm(const TeamData& data, const std::vector<PeerOutcome>& peers,
                     SwarmResult* result);

// Runs the same team with consensus::RunTeam in this process and fills
// result->in_process.
Status CompareInProcess(const TeamData& data, const consensus::AgentOptions& options,
                        SwarmResult* result);

}  // namespace cmap::peers

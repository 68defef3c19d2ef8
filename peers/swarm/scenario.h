// SwarmScenario: a back-end-only team run for `cmap swarm`, from
// configs/scenarios/<name>.yaml. Compatible with the simulation's scenario
// files where they overlap (name, team: {name, peers}); the simulation's own
// sections (world, robots, ...) are not read here, and unknown keys are an
// error naming key and file.
//
//   name: blocks4
//   data:                       # exactly one of g2o_folder, g2o_file and dataset
//     g2o_folder: DIR           # DIR/0.g2o .. DIR/N-1.g2o, one per robot
//     dataset: DIR              # a recording (docs/DATASET.md): peers run the front end
//     g2o_file: FILE            # one graph, split into split_robots
//     split_robots: 5           #   contiguous blocks (consensus::SplitContiguous)
//     ground_truth_g2o: FILE    # optional; same vertex ids as the data
//   team: {name: blocks4, peers: [robot0, robot1, ...]}   # configs/peers/<peer>.yaml
//   swarm:
//     peer_config_dir: configs/peers
//     domain_id: -1             # -1: one derived from the launcher's pid
//     timeout_s: 60
//     settle_s: 1.0             # convergence must hold this long
//     faults: [{kind: kill|pause|restart|restart-fresh, peer: robot1, at_s: 3, duration_s: 2},
//              {kind: loss, percent: 30, at_s: 0, duration_s: 0},
//              {kind: partition, groups: [[robot0, robot1], [robot2, robot3]], at_s: 5, duration_s: 20}]
//
// A simulation scenario (configs/scenarios/lunar_*.yaml, with `robots`) is
// read too: its simulation sections are skipped, and the recording comes
// from `--data` (what `cmap sim` wrote) unless data.dataset names it.
//
// Relative paths are relative to the working directory (run from the
// checkout root, as the tests do).
#pragma once

#include <string>
#include <vector>

#include "common/status.h"

namespace cmap::peers {

struct Fault {
  // Process faults name one peer; network faults (loss, partition) act on
  // the links and need the team in network namespaces (cmap swarm --netns).
  enum class Kind { kKill, kPause, kRestart, kRestartFresh, kLoss, kPartition };
  Kind kind = Kind::kKill;
  std::string peer;         // process faults
  double at_s = 0.0;        // after the launch of the first peer
  // pause: SIGSTOP at at_s, SIGCONT at at_s + duration_s; loss and
  // partition end (heal) then, or never with 0.
  double duration_s = 0.0;
  int percent = 0;                               // loss: of the packets every peer receives
  std::vector<std::vector<std::string>> groups;  // partition: peers in different groups are cut apart

  bool network() const { return kind == Kind::kLoss || kind == Kind::kPartition; }
};
const char* FaultKindName(Fault::Kind kind);
// "robot1@3" (kill, restart, restart-fresh: its state files removed first,
// as on a replaced computer), "robot1@3:2" (pause), "30%" or "30%@5:10"
// (loss: from 5 s for 10 s), "robot0,robot1|robot2,robot3@5:20" (partition).
StatusOr<Fault> ParseFault(Fault::Kind kind, const std::string& text);
// Whether `f` is well formed for a team of `peers`; `why` names the defect.
bool FaultIsValid(const Fault& f, const std::vector<std::string>& peers, std::string* why);

struct SwarmScenario {
  std::string name;
  std::string g2o_folder;
  std::string g2o_file;
  int split_robots = 0;
  std::string ground_truth_g2o;
  std::string dataset;
  bool simulation = false;  // a cmap sim scenario: data comes from --data
  std::string team_name;
  std::vector<std::string> peers;
  std::string peer_config_dir = "configs/peers";
  int domain_id = -1;
  double timeout_s = 60.0;
  double settle_s = 1.0;
  std::vector<Fault> faults;
  // A simulation scenario's outliers.false_team_matches, over the team: each peer adds its
  // share to its own team matches (cmap-peer --false-team-matches).
  int false_team_matches = 0;

  bool IsValid(std::string* why) const;
};

StatusOr<SwarmScenario> LoadSwarmScenario(const std::string& path);

}  // namespace cmap::peers

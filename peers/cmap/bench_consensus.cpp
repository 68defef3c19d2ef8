// `cmap bench consensus`: the distributed solver over the in-process bus,
// against the centralised solver on the same graph and weights.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cmap/commands.h"
#include "consensus/local_problem.h"
#include "consensus/partition.h"
#include "consensus/team.h"
#include "graph/chi2.h"
#include "io/g2o_io.h"

namespace cmap::cli {
namespace {

struct BenchConsensusArgs {
  std::string input;
  int robots = 0;
  std::string mode = "full";
  std::string weights;  // default: unit for dgs, file for full
  std::string information = "strict";
  double rotation_tolerance = 1e-2;
  double pose_tolerance = 1e-2;
  double refine_decrease = 1e-7;
  double refine_step_m = 1e-3;
  double refine_gamma = 1.8;
  double gamma = 1.0;
  int init_sweeps = 20;
  int refine_iterations = 10;
  int max_sweeps = 1000;
  int coarse_interval = consensus::AgentOptions{}.coarse_interval;
  int coarse_chunk = consensus::AgentOptions{}.coarse_chunk_poses;
  int threads = 1;
  bool json = false;
};

// Unit weights: the reference DGS ignores the files' information matrices.
void SetUnitInformation(std::vector<RobotSubgraph>* team) {
  for (auto& sub : *team) {
    PoseGraph g;
    for (const auto& [k, p] : sub.inner.poses()) (void)g.AddPose(k, p);
    for (auto c : sub.inner.constraints()) {
      c.information = Matrix6d::Identity();
      (void)g.AddConstraint(c);
    }
    for (Key k : sub.inner.fixed()) (void)g.SetFixed(k);
    sub.inner = std::move(g);
    for (auto& c : sub.separators) c.information = Matrix6d::Identity();
  }
}

// The centralised reference in the team's gauge (consensus/ordering.h: the
// lowest robot id's lowest vertex keeps its pose). Left to itself the
// centralised solver fixes the lowest key, which beyond 26 robots belongs to
// robot 26 (Symbol 'A' sorts before 'a'), and the pose errors then compared
// two gauges: blocks_world/49robots showed 21 m between estimates that differ
// by a rigid motion to 0.2 mm.
void UseTheTeamsGauge(const std::vector<RobotSubgraph>& team, PoseGraph* central) {
  if (!central->fixed().empty() || central->HasAbsoluteConstraints()) return;
  const RobotSubgraph* holder = nullptr;
  for (const auto& sub : team)
    if (sub.inner.num_poses() > 0 && (!holder || sub.robot < holder->robot)) holder = &sub;
  if (holder) (void)central->SetFixed(holder->inner.poses().begin()->first);
}

double MaxPoseError(const PoseGraph& a, const PoseGraph& b) {
  double worst = 0.0;
  for (const auto& [key, pose] : a.poses()) worst = std::max(worst, TranslationDistance(pose, b.pose(key)));
  return worst;
}

int RunBenchConsensus(const BenchConsensusArgs& args) {
  G2oReadOptions read_options;
  if (args.information == "repair") read_options.information = InformationPolicy::kRepair;
  StatusOr<std::vector<RobotSubgraph>> team = InvalidArgument("no input");
  if (std::filesystem::is_directory(args.input)) {
    auto folder = ReadMultiRobotFolder(args.input, read_options);
    if (!folder.ok()) team = folder.status();
    else team = folder->robots;
  } else {
    auto file = ReadG2o(args.input, read_options);
    if (!file.ok()) team = file.status();
    else team = consensus::SplitContiguous(file->graph, args.robots);
  }
  if (!team.ok()) {
    std::cerr << "cmap bench consensus: " << team.status().message() << "\n";
    return 1;
  }
  const bool dgs = args.mode == "dgs";
  const std::string weights = args.weights.empty() ? (dgs ? "unit" : "file") : args.weights;
  if (weights == "unit") SetUnitInformation(&*team);

  consensus::TeamOptions options;
  options.agent.mode = dgs ? consensus::Mode::kDgs : consensus::Mode::kFull;
  options.agent.weights = weights == "unit" ? ChordalWeights::kUnit : ChordalWeights::kInformation;
  options.agent.rotation_change_tolerance = args.rotation_tolerance;
  options.agent.pose_change_tolerance = args.pose_tolerance;
  options.agent.refine_relative_decrease = args.refine_decrease;
  options.agent.refine_step_m = args.refine_step_m;
  options.agent.refine_gamma = args.refine_gamma;
  options.agent.gamma = args.gamma;
  options.agent.full_mode_initialisation_sweeps = args.init_sweeps;
  options.agent.refine_local_iterations = args.refine_iterations;
  options.agent.max_sweeps_per_phase = args.max_sweeps;
  options.agent.coarse_interval = args.coarse_interval;
  options.agent.coarse_chunk_poses = args.coarse_chunk;
  // The agents of a tick step side by side on `threads` threads; the result
  // is the same for any count (consensus/team.h), only the seconds change.
  consensus::TaskPool pool(args.threads);
  options.pool = &pool;
  auto result = consensus::RunTeam(*team, options);
  if (!result.ok()) {
    std::cerr << "cmap bench consensus: " << result.status().message() << "\n";
    return 1;
  }
  auto merged = consensus::MergeTeam(*team);
  if (!merged.ok()) {
    std::cerr << "cmap bench consensus: " << merged.status().message() << "\n";
    return 1;
  }
  PoseGraph central = *merged;
  UseTheTeamsGauge(*team, &central);
  SolverOptions central_options;
  central_options.chordal_weights = options.agent.weights;
  const SolverSummary cs = SolvePoseGraph(central_options, &central);
  const double central_chi2 = cs.final_chi2;
  nlohmann::json j = {
      {"input", args.input},
      {"robots", team->size()},
      {"mode", args.mode},
      {"weights", weights},
      {"converged", result->converged},
      {"sweeps_rotation", result->sweeps_rotation},
      {"sweeps_pose", result->sweeps_pose},
      {"sweeps_refine", result->sweeps_refine},
      {"sweeps_coarse", result->sweeps_coarse},
      {"initial_chordal_cost", consensus::ChordalCost(*merged)},
      {"final_chordal_cost", consensus::ChordalCost(result->estimate)},
      {"final_chi2", GraphChi2(result->estimate)},
      {"centralised_chi2", central_chi2},
      {"relative_gap", (GraphChi2(result->estimate) - central_chi2) / central_chi2},
      {"max_pose_error_vs_centralised_m", MaxPoseError(result->estimate, central)},
      {"bytes_total", result->bytes_total},
      {"bytes_max_robot", result->bytes_max_robot},
      {"threads", args.threads},
      {"seconds", result->wall_s},
      {"centralised_seconds", cs.seconds}};
  if (args.json) {
    std::cout << j.dump() << "\n";
  } else {
    for (const auto& [k, v] : j.items()) fmt::print("{:<34} {}\n", k, v.dump());
  }
  return 0;
}

}  // namespace

void RegisterBenchConsensusCommand(CLI::App& bench, int& exit_code) {
  auto args = std::make_shared<BenchConsensusArgs>();
  CLI::App* cmd = bench.add_subcommand("consensus", "Distributed solver over the in-process bus");
  cmd->add_option("--input", args->input, "g2o file (split with --robots) or multi-robot folder")->required();
  cmd->add_option("--robots", args->robots, "contiguous blocks of vertex ids (single-file input)");
  cmd->add_option("--mode", args->mode, "dgs | full")->check(CLI::IsMember({"dgs", "full"}));
  cmd->add_option("--weights", args->weights, "file | unit (default: unit for dgs, file for full)")
      ->check(CLI::IsMember({"file", "unit"}));
  cmd->add_option("--information", args->information, "strict | repair")
      ->check(CLI::IsMember({"strict", "repair"}));
  cmd->add_option("--rotation-tolerance", args->rotation_tolerance, "stage-1 change threshold");
  cmd->add_option("--pose-tolerance", args->pose_tolerance, "stage-2 change threshold");
  cmd->add_option("--refine-decrease", args->refine_decrease, "stage-3 relative cost decrease");
  cmd->add_option("--refine-step", args->refine_step_m, "stage-3 largest pose move (m)");
  cmd->add_option("--refine-gamma", args->refine_gamma, "stage-3 over-relaxation in (0, 2)");
  cmd->add_option("--gamma", args->gamma, "stage-1/2 over-relaxation in (0, 2)");
  cmd->add_option("--init-sweeps", args->init_sweeps, "full mode: cap on stage-1/2 sweeps");
  cmd->add_option("--refine-iterations", args->refine_iterations, "stage-3 Ceres iterations per local solve");
  cmd->add_option("--max-sweeps", args->max_sweeps, "cap on sweeps per phase");
  cmd->add_option("--coarse-interval", args->coarse_interval,
                  "stage 3: a coarse (rigid per-chunk) sweep every N sweeps, 0 = off");
  cmd->add_option("--coarse-chunk", args->coarse_chunk,
                  "stage 3: key indices per coarse rigid motion, 0 = one per robot");
  cmd->add_option("--threads", args->threads, "threads stepping the agents (same result for any count)")
      ->check(CLI::Range(1, 64));
  cmd->add_flag("--json", args->json, "print one JSON object");
  cmd->callback([args, &exit_code] { exit_code = RunBenchConsensus(*args); });
}

}  // namespace cmap::cli

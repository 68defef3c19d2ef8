// `cmap bench consensus`: the distributed solver over the in-process bus,
// against the centralised solver on the same graph and weights; one case, or
// with --write-docs the standard suite (bench_consensus_docs.cpp).
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cmap/bench_consensus.h"
#include "cmap/commands.h"
#include "cmap/paths.h"
#include "consensus/local_problem.h"
#include "consensus/partition.h"
#include "consensus/team.h"
#include "graph/chi2.h"
#include "io/g2o_io.h"
#include "outliers/chi2_quantile.h"
#include "outliers/team_pcm.h"

namespace cmap::cli {
namespace {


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
// two gauges: estimates that differ only by a rigid motion showed metres.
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

// Unknown-tag lines are skipped and counted (`skipped_lines`): the PCM
// sets' upstream files carry a truncated fragment.
StatusOr<std::vector<RobotSubgraph>> ReadTeam(const BenchConsensusArgs& args, int* skipped_lines) {
  G2oReadOptions read_options;
  if (args.information == "repair") read_options.information = InformationPolicy::kRepair;
  read_options.skip_unknown_lines = true;
  if (std::filesystem::is_directory(args.input)) {
    auto folder = ReadMultiRobotFolder(args.input, read_options);
    if (!folder.ok()) return folder.status();
    *skipped_lines = folder->skipped_lines;
    return folder->robots;
  }
  auto file = ReadG2o(args.input, read_options);
  if (!file.ok()) return file.status();
  *skipped_lines = file->skipped_lines;
  return consensus::SplitContiguous(file->graph, args.robots);
}

std::string Weights(const BenchConsensusArgs& args) {
  return args.weights.empty() ? (args.mode == "dgs" ? "unit" : "file") : args.weights;
}

consensus::AgentOptions AgentOptionsFrom(const BenchConsensusArgs& args) {
  consensus::AgentOptions agent;
  agent.mode = args.mode == "dgs" ? consensus::Mode::kDgs : consensus::Mode::kFull;
  agent.weights = Weights(args) == "unit" ? ChordalWeights::kUnit : ChordalWeights::kInformation;
  agent.rotation_change_tolerance = args.rotation_tolerance;
  agent.pose_change_tolerance = args.pose_tolerance;
  agent.refine_relative_decrease = args.refine_decrease;
  agent.refine_step_m = args.refine_step_m;
  agent.refine_gamma = args.refine_gamma;
  agent.gamma = args.gamma;
  agent.full_mode_initialisation_sweeps = args.init_sweeps;
  agent.refine_local_iterations = args.refine_iterations;
  agent.max_sweeps_per_phase = args.max_sweeps;
  agent.coarse_interval = args.coarse_interval;
  agent.coarse_chunk_poses = args.coarse_chunk;
  return agent;
}

nlohmann::json CaseJson(const BenchConsensusArgs& args, const std::vector<RobotSubgraph>& team,
                        const PoseGraph& merged, const consensus::TeamResult& result,
                        const PoseGraph& central, const SolverSummary& cs, const SolverOptions& losses) {
  const double chi2 = GraphChi2(result.estimate);
  const double cost = GraphRobustCost(result.estimate, losses), central_cost = GraphRobustCost(central, losses);
  return {{"input", args.input},
          {"robots", team.size()},
          {"mode", args.mode},
          {"weights", Weights(args)},
          {"converged", result.converged},
          {"sweeps_rotation", result.sweeps_rotation},
          {"sweeps_pose", result.sweeps_pose},
          {"sweeps_refine", result.sweeps_refine},
          {"sweeps_coarse", result.sweeps_coarse},
          {"initial_chordal_cost", consensus::ChordalCost(merged)},
          {"final_chordal_cost", consensus::ChordalCost(result.estimate)},
          {"final_chi2", chi2},
          {"centralised_chi2", cs.final_chi2},
          {"robust", losses.separator_loss.ToString()},
          {"final_cost", cost},
          {"centralised_cost", central_cost},
          {"relative_gap", (cost - central_cost) / central_cost},
          {"max_pose_error_vs_centralised_m", MaxPoseError(result.estimate, central)},
          {"bytes_total", result.bytes_total},
          {"bytes_max_robot", result.bytes_max_robot},
          {"threads", args.threads},
          {"seconds", result.wall_s},
          {"centralised_seconds", cs.seconds}};
}

int CountSeparators(const PoseGraph& merged) {
  int n = 0;
  for (const auto& c : merged.constraints()) n += c.kind == ConstraintKind::kSeparator ? 1 : 0;
  return n;
}

// The PCM figures: what was rejected (as the input's own vertex ids, so that
// anyone can score them against labels of their own) and what it cost.
nlohmann::json OutlierJson(const BenchConsensusArgs& args, const outliers::TeamPcmReport& report,
                           double threshold) {
  // Parallel separators join the same two vertices (the 16-robot PCM set has
  // an inlier and an outlier between one pair), so each rejected one also
  // has its measurement [x, y, z, qx, qy, qz, qw] and verdict, in the same order.
  nlohmann::json rejected = nlohmann::json::array(), measurements = nlohmann::json::array(),
                 verdicts = nlohmann::json::array();
  for (const auto& v : report.rejected_separators) {
    rejected.push_back({v.measurement.from, v.measurement.to});
    const auto& t = v.measurement.T_from_to.translation;
    const auto& q = v.measurement.T_from_to.rotation;
    measurements.push_back({t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()});
    verdicts.push_back({{"verdict", outliers::VerdictName(v.verdict)}, {"consistent_with", v.consistent_with}});
  }
  nlohmann::json rejected_closures = nlohmann::json::array();
  for (const auto& v : report.rejected_loop_closures)
    rejected_closures.push_back({v.measurement.from, v.measurement.to});
  nlohmann::json pairs = nlohmann::json::array();
  double max_pair_s = 0.0, total_s = 0.0;
  bool exact = true;
  int invalid = 0;
  for (const auto& p : report.separator_pairs) {
    pairs.push_back({{"robots", {p.robot_a, p.robot_b}}, {"separators", p.measurements},
                     {"rejected", p.rejected}, {"invalid", p.invalid}, {"exact", p.exact},
                     {"cpu_seconds", p.cpu_seconds}});
    max_pair_s = std::max(max_pair_s, p.cpu_seconds);
    total_s += p.cpu_seconds;
    exact = exact && p.exact;
    invalid += p.invalid;
  }
  return {{"outliers", args.outliers},
          {"pcm_probability", args.pcm_probability},
          {"pcm_threshold", threshold},
          {"separators_rejected", report.rejected_separators.size()},
          {"separators_invalid", invalid},
          {"rejected", rejected},
          {"rejected_measurements", measurements},
          {"rejected_verdicts", verdicts},
          {"loop_closures", report.loop_closures_total},
          {"loop_closures_rejected", report.rejected_loop_closures.size()},
          {"rejected_loop_closures", rejected_closures},
          {"pcm_exact", exact},
          {"pcm_cpu_seconds_max_pair", max_pair_s},
          {"pcm_cpu_seconds_total", total_s},
          {"pcm_pairs", pairs}};
}

struct CommandArgs {
  BenchConsensusArgs run;
  bool json = false;
  bool write_docs = false;
  std::string data_dir;
};

int RunBenchConsensus(const CommandArgs& args) {
  if (args.write_docs) return WriteConsensusDocs(args.data_dir, args.run.threads);
  if (args.run.input.empty()) {
    std::cerr << "cmap bench consensus: --input is required (or --write-docs)\n";
    return 2;
  }
  auto j = RunConsensusCase(args.run);
  if (!j.ok()) {
    std::cerr << "cmap bench consensus: " << j.status().message() << "\n";
    return 1;
  }
  if (args.json) {
    std::cout << j->dump() << "\n";
  } else {
    for (const auto& [k, v] : j->items()) fmt::print("{:<34} {}\n", k, v.dump());
  }
  return 0;
}

}  // namespace

StatusOr<nlohmann::json> RunConsensusCase(const BenchConsensusArgs& args) {
  int skipped_lines = 0;
  auto team = ReadTeam(args, &skipped_lines);
  if (!team.ok()) return team.status();
  auto before = consensus::MergeTeam(*team);
  if (!before.ok()) return before.status();
  nlohmann::json extra = {{"separators", CountSeparators(*before)}, {"skipped_lines", skipped_lines},
                          {"outliers", args.outliers}, {"separators_rejected", 0},
                          {"rejected", nlohmann::json::array()}};
  // PCM sees the files' information (before unit weights replace it).
  if (args.outliers == "pcm") {
    outliers::TeamPcmOptions pcm;
    pcm.pcm.probability = args.pcm_probability;
    auto report = outliers::FilterTeam(pcm, &*team);
    if (!report.ok()) return report.status();
    extra.update(OutlierJson(args, *report, *outliers::Chi2Quantile(args.pcm_probability, 6)));
  }
  if (Weights(args) == "unit") SetUnitInformation(&*team);
  auto loss = RobustLoss::Parse(args.robust);
  if (!loss.ok()) return loss.status();
  consensus::TeamOptions options;
  options.agent = AgentOptionsFrom(args);
  options.agent.local_solver.separator_loss = options.agent.local_solver.loop_closure_loss = *loss;
  // The agents of a tick step side by side on `threads` threads; the result
  // is the same for any count (consensus/team.h), only the seconds change.
  consensus::TaskPool pool(args.threads);
  options.pool = &pool;
  auto result = consensus::RunTeam(*team, options);
  if (!result.ok()) return result.status();
  auto merged = consensus::MergeTeam(*team);
  if (!merged.ok()) return merged.status();
  PoseGraph central = *merged;
  UseTheTeamsGauge(*team, &central);
  SolverOptions central_options;
  central_options.chordal_weights = options.agent.weights;
  central_options.separator_loss = central_options.loop_closure_loss = *loss;
  const SolverSummary cs = SolvePoseGraph(central_options, &central);
  if (!cs.ok()) return Internal("centralised reference: " + cs.message);
  if (!args.out.empty()) CMAP_RETURN_IF_ERROR(WriteG2o(args.out, result->estimate));
  nlohmann::json j = CaseJson(args, *team, *merged, *result, central, cs, central_options);
  j.update(extra);
  return j;
}

void RegisterBenchConsensusCommand(CLI::App& bench, int& exit_code) {
  auto command = std::make_shared<CommandArgs>();
  BenchConsensusArgs* args = &command->run;
  CLI::App* cmd = bench.add_subcommand("consensus", "Distributed solver over the in-process bus");
  cmd->add_option("--input", args->input, "g2o file (split with --robots) or multi-robot folder");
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
  cmd->add_option("--outliers", args->outliers, "none | pcm: pairwise consistency maximisation before the solve")
      ->check(CLI::IsMember({"none", "pcm"}));
  cmd->add_option("--pcm-probability", args->pcm_probability,
                  "PCM: chi2_6 quantile probability of the consistency test")
      ->check(CLI::Range(1e-9, 1.0 - 1e-9));
  cmd->add_option("--robust", args->robust, "none | huber:B | cauchy:C | gnc-tls:C on separators and loop closures, both solves");
  cmd->add_option("--out", args->out, "write the team's final estimate (every robot's vertices) as g2o");
  cmd->add_flag("--json", command->json, "print one JSON object");
  cmd->add_flag("--write-docs", command->write_docs,
                "run the standard suite (DGS beside distributed-mapper, full mode with 2/5/10 robots on "
                "the pgo3d sets) into docs/BENCHMARKS.md; ignores the other options but --threads");
  cmd->add_option("--data-dir", command->data_dir, "--write-docs: the shared data folder (default ../shared/data)");
  cmd->callback([command, &exit_code] { exit_code = RunBenchConsensus(*command); });
}

}  // namespace cmap::cli

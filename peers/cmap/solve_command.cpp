// `cmap solve FILE_OR_DIR`: the centralised solver on a g2o file or a
// multi-robot folder, printing a result table or one JSON object.
#include <fmt/format.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "cmap/commands.h"
#include "graph/pose_graph_solver.h"
#include "io/g2o_io.h"

namespace cmap::cli {
namespace {

struct SolveArgs {
  std::string input;
  std::string robust = "none";
  std::string init = "chordal";
  std::string information = "strict";
  std::string out;
  int max_iterations = 100;
  int threads = 1;
  bool json = false;
  bool verbose = false;
};

int RunSolve(const SolveArgs& args) {
  auto loss = RobustLoss::Parse(args.robust);
  auto init = ParseInitialGuess(args.init);
  for (const Status& s : {loss.status(), init.status()}) {
    if (!s.ok()) {
      std::cerr << "cmap solve: " << s.message() << "\n";
      return 2;
    }
  }
  G2oReadOptions read_options;
  read_options.information =
      args.information == "repair" ? InformationPolicy::kRepair : InformationPolicy::kStrict;
  auto read = ReadGraph(args.input, read_options);
  if (!read.ok()) {
    std::cerr << "cmap solve: " << read.status().message() << "\n";
    return 1;
  }
  for (const std::string& w : read->warnings) std::cerr << "cmap solve: warning: " << w << "\n";
  SolverOptions options = SolverOptions::Centralised();
  options.SetLoss(*loss);
  options.initial_guess = *init;
  options.max_iterations = args.max_iterations;
  options.num_threads = args.threads;
  options.log_progress = args.verbose;
  PoseGraph& graph = read->graph;
  const SolverSummary summary = SolvePoseGraph(options, &graph);
  if (!summary.ok()) {
    std::cerr << "cmap solve: " << summary.message << "\n";
    return 1;
  }
  if (!args.out.empty()) {
    if (Status s = WriteG2o(args.out, graph); !s.ok()) {
      std::cerr << "cmap solve: " << s.message() << "\n";
      return 1;
    }
  }
  if (args.json) {
    nlohmann::json j = {{"vertices", graph.num_poses()},
                        {"edges", graph.num_constraints()},
                        {"input_chi2", summary.input_chi2},
                        {"initial_chi2", summary.initial_chi2},
                        {"final_chi2", summary.final_chi2},
                        {"iterations", summary.iterations},
                        {"seconds", summary.seconds},
                        {"initialization_seconds", summary.initialization_seconds},
                        {"termination", SolverTerminationName(summary.termination)},
                        {"repaired_information", read->repaired_information},
                        {"separator_copies_differing", read->warnings.size()},
                        {"init", args.init},
                        {"robust", loss->ToString()}};
    std::cout << j.dump() << "\n";
    return 0;
  }
  fmt::print("{:<24} {}\n", "input", args.input);
  fmt::print("{:<24} {}\n", "vertices", graph.num_poses());
  fmt::print("{:<24} {}\n", "edges", graph.num_constraints());
  if (read->repaired_information > 0) {
    fmt::print("{:<24} {}\n", "repaired information", read->repaired_information);
  }
  if (!read->warnings.empty()) fmt::print("{:<24} {}\n", "differing copies", read->warnings.size());
  fmt::print("{:<24} {}\n", "initialisation", args.init);
  fmt::print("{:<24} {}\n", "robust loss", loss->ToString());
  fmt::print("{:<24} {:.6f}\n", "chi2 of file guess", summary.input_chi2);
  fmt::print("{:<24} {:.6f}\n", "initial chi2", summary.initial_chi2);
  fmt::print("{:<24} {:.6f}\n", "final chi2", summary.final_chi2);
  fmt::print("{:<24} {}\n", "iterations", summary.iterations);
  fmt::print("{:<24} {:.3f}\n", "seconds", summary.seconds);
  fmt::print("{:<24} {}\n", "termination", SolverTerminationName(summary.termination));
  return 0;
}

}  // namespace

void RegisterSolveCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<SolveArgs>();
  CLI::App* cmd = app.add_subcommand("solve", "Centralised pose-graph optimisation (g2o SE3)");
  cmd->add_option("input", args->input, "g2o file or multi-robot folder (0.g2o .. N-1.g2o)")
      ->required();
  cmd->add_option("--robust", args->robust, "none | huber:B | cauchy:C | gnc-tls:C (TLS at chi2 C^2, graduated)");
  cmd->add_option("--init", args->init, "chordal | odometry | file")
      ->check(CLI::IsMember({"chordal", "odometry", "file"}));
  cmd->add_option("--information", args->information,
                  "strict: refuse non-positive-definite information; repair: fix and count them")
      ->check(CLI::IsMember({"strict", "repair"}));
  cmd->add_option("--out", args->out, "write the optimised graph (g2o)");
  cmd->add_option("--max-iterations", args->max_iterations, "Levenberg-Marquardt iteration cap");
  cmd->add_option("--threads", args->threads, "Ceres evaluation threads")->check(CLI::PositiveNumber);
  cmd->add_flag("--json", args->json, "print one JSON object");
  cmd->add_flag("--verbose", args->verbose, "print Ceres' per-iteration log");
  cmd->callback([args, &exit_code] { exit_code = RunSolve(*args); });
}

}  // namespace cmap::cli

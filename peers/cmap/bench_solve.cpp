// `cmap bench solve`: the centralised solver on the pgo3d benchmarks, from
// chordal and from odometry initialisation, as a markdown table that can be
// written into docs/BENCHMARKS.md.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>

#include "cmap/bench_record.h"
#include "cmap/commands.h"
#include "cmap/paths.h"
#include "graph/pose_graph_solver.h"
#include "io/g2o_io.h"

namespace cmap::cli {
namespace {

struct Dataset {
  const char* file;
  double best_chi2;
  bool repair;
};

// Best known chi2 from the g2o tool (LM, CHOLMOD), quoted in issue 2.
const Dataset kDatasets[] = {
    {"tinyGrid3D.g2o", 6.727882, false},    {"smallGrid3D.g2o", 458.1538, false},
    {"sphere2500.g2o", 727.1495, false},    {"parking-garage.g2o", 1.238684, false},
    {"torus3D.g2o", 14574.75, false},       {"cubicle.g2o", 2379.91, true},
};

struct BenchSolveArgs {
  std::string data_dir;
  std::string only;
  int threads = 2;
  bool write_docs = false;
};

std::string Row(const Dataset& d, const std::string& init, const PoseGraph& graph,
                const SolverSummary& s) {
  return fmt::format("| {} | {} | {} | {} | {:.6g} | {:.7g} | {:+.4f} % | {} | {:.2f} |\n",
                     d.file, init, graph.num_poses(), graph.num_constraints(), s.initial_chi2,
                     s.final_chi2, 100.0 * (s.final_chi2 - d.best_chi2) / d.best_chi2, s.iterations,
                     s.seconds);
}

int RunBenchSolve(const BenchSolveArgs& args) {
  const BenchStart start = StartBench();
  const std::string dir = args.data_dir.empty() ? SharedDataDir() + "/pgo3d_benchmarks" : args.data_dir;
  std::string table =
      "| dataset | init | vertices | edges | initial chi2 | final chi2 | vs best known | iterations "
      "| seconds |\n|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
  std::cout << table << std::flush;
  for (const Dataset& d : kDatasets) {
    if (!args.only.empty() && args.only != d.file) continue;
    for (const char* init : {"chordal", "odometry"}) {
      G2oReadOptions read_options;
      if (d.repair) read_options.information = InformationPolicy::kRepair;
      auto read = ReadG2o((std::filesystem::path(dir) / d.file).string(), read_options);
      if (!read.ok()) {
        std::cerr << "cmap bench solve: " << read.status().message() << "\n";
        return 1;
      }
      SolverOptions options = SolverOptions::Centralised();
      options.initial_guess = *ParseInitialGuess(init);
      options.num_threads = args.threads;
      const SolverSummary s = SolvePoseGraph(options, &read->graph);
      if (!s.ok()) {
        std::cerr << "cmap bench solve: " << d.file << ": " << s.message << "\n";
        return 1;
      }
      const std::string row = Row(d, init, read->graph, s);
      std::cout << row << std::flush;
      table += row;
    }
  }
  if (args.write_docs) {
    const std::string section = fmt::format(
        "## Centralised solver\n\nCeres LM, SuiteSparse sparse normal Cholesky, {} threads; chi2 in g2o's "
        "convention; cubicle read with `--information repair`; \"vs best known\" is against the g2o-tool "
        "optimum quoted in issue 2; seconds include initialisation, exclude file reading.\n\n{}\n{}",
        args.threads, table, BenchFooter(start));
    std::string error;
    if (!UpdateBenchmarksSection("bench-solve", section, &error)) {
      std::cerr << "cmap bench solve: " << error << "\n";
      return 1;
    }
  }
  return 0;
}

}  // namespace

void RegisterBenchSolveCommand(CLI::App& bench, int& exit_code) {
  auto args = std::make_shared<BenchSolveArgs>();
  CLI::App* cmd = bench.add_subcommand("solve", "Centralised solver on the pgo3d benchmarks");
  cmd->add_option("--data-dir", args->data_dir, "folder of the pgo3d benchmark g2o files");
  cmd->add_option("--only", args->only, "run one file, e.g. sphere2500.g2o");
  cmd->add_option("--threads", args->threads, "Ceres threads")->check(CLI::PositiveNumber);
  cmd->add_flag("--write-docs", args->write_docs, "write the table into docs/BENCHMARKS.md");
  cmd->callback([args, &exit_code] { exit_code = RunBenchSolve(*args); });
}

}  // namespace cmap::cli

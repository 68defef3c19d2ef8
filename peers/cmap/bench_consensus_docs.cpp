// `cmap bench consensus --write-docs`: the standard suite behind the
// `bench-consensus` block of docs/BENCHMARKS.md. Everything in the block is
// computed by this run, the published distributed-mapper figures it is
// compared with excepted (quoted below with their source).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "cmap/bench_consensus.h"
#include "cmap/bench_record.h"
#include "cmap/paths.h"

namespace cmap::cli {
namespace {

using nlohmann::json;

// distributed-mapper's DGS on its own blocks_world folders (sweeps rotation /
// pose; final cost), as quoted from its runs in issue 3.
struct PublishedDgs {
  int robots;
  double threshold;
  const char* sweeps;
  double cost;
};
constexpr PublishedDgs kDistributedMapper[] = {
    {4, 1e-1, "2/3", 3.26267},     {16, 1e-1, "8/6", 11.6915},     {49, 1e-1, "6/12", 40.603},
    {4, 1e-2, "5/40", 3.24026},    {16, 1e-2, "78/83", 11.6074},   {49, 1e-2, "91/144", 39.8794},
    {4, 1e-3, "164/222", 3.23739}, {16, 1e-3, "153/487", 11.6139}, {49, 1e-3, "185/920", 39.8573},
};

// The pgo3d sets split into contiguous robots. tinyGrid3D (9 vertices) is
// too small for 10 robots; cubicle's information matrices need repair.
struct FullModeSet {
  const char* file;
  bool repair;
};
constexpr FullModeSet kFullModeSets[] = {{"smallGrid3D", false},
                                         {"sphere2500", false},
                                         {"torus3D", false},
                                         {"parking-garage", false},
                                         {"cubicle", true}};
constexpr int kTeamSizes[] = {2, 5, 10};

StatusOr<json> RunLogged(const BenchConsensusArgs& args) {
  const std::string split = args.robots > 0 ? fmt::format(" split into {} robots", args.robots) : "";
  std::cerr << fmt::format("cmap bench consensus: {}{}, {} mode ...\n", args.input, split, args.mode)
            << std::flush;
  return RunConsensusCase(args);
}

// 1e-2 rather than printf's 1e-02.
std::string Threshold(double t) { return fmt::format("1e{}", static_cast<int>(std::lround(std::log10(t)))); }

StatusOr<std::string> DgsTable(const std::string& data, int threads) {
  std::string t =
      "| robots | threshold | rotation/pose sweeps | initial cost | distributed cost | seconds | "
      "distributed-mapper (sweeps; cost) | cost difference "
      "|\n|---|---|---|---:|---:|---:|---|---:|\n";
  for (const PublishedDgs& p : kDistributedMapper) {
    BenchConsensusArgs args;
    args.input =
        fmt::format("{}/multirobot_distributed_mapper/blocks_world/{}robots", data, p.robots);
    args.mode = "dgs";
    args.rotation_tolerance = args.pose_tolerance = p.threshold;
    args.threads = threads;
    auto j = RunLogged(args);
    if (!j.ok()) return j.status();
    const double cost = (*j)["final_chordal_cost"];
    t += fmt::format("| {} | {} | {}/{} | {:.6g} | {:.6g} | {:.2f} | {}; {} | {:+.2f} % |\n",
                     p.robots, Threshold(p.threshold), (*j)["sweeps_rotation"].get<int>(),
                     (*j)["sweeps_pose"].get<int>(), (*j)["initial_chordal_cost"].get<double>(),
                     cost, (*j)["seconds"].get<double>(), p.sweeps, p.cost,
                     100.0 * (cost - p.cost) / p.cost);
  }
  return t;
}

std::string FullModeRow(const std::string& name, const json& j) {
  return fmt::format(
      "| {} | {} | {} | {} / {} / {} ({}) | {:.1e} | {:.1f} mm | {:.2f} | {:.2f} | {:.2f} |\n",
      name, j["robots"].get<int>(), j["converged"].get<bool>() ? "yes" : "**no**",
      j["sweeps_rotation"].get<int>(), j["sweeps_pose"].get<int>(), j["sweeps_refine"].get<int>(),
      j["sweeps_coarse"].get<int>(), j["relative_gap"].get<double>(),
      1e3 * j["max_pose_error_vs_centralised_m"].get<double>(),
      j["bytes_total"].get<double>() / 1e6, j["seconds"].get<double>(),
      j["centralised_seconds"].get<double>());
}

// What the rows show, computed from them: how many converged by the solver's
// own rule, and the largest gap and pose error.
std::string FullModeFindings(const std::vector<std::pair<std::string, json>>& runs) {
  int converged = 0;
  const std::pair<std::string, json>* worst_gap = nullptr;
  const std::pair<std::string, json>* worst_pose = nullptr;
  for (const auto& run : runs) {
    converged += run.second["converged"].get<bool>();
    if (!worst_gap || run.second["relative_gap"] > worst_gap->second["relative_gap"])
      worst_gap = &run;
    if (!worst_pose || run.second["max_pose_error_vs_centralised_m"] >
                           worst_pose->second["max_pose_error_vs_centralised_m"])
      worst_pose = &run;
  }
  if (runs.empty()) return "";
  return fmt::format(
      "{} of {} runs converged by the solver's own rule. Largest relative gap: {:.1e} ({}, {} "
      "robots); "
      "largest pose error against the centralised poses: {:.1f} mm ({}, {} robots).\n",
      converged, runs.size(), worst_gap->second["relative_gap"].get<double>(), worst_gap->first,
      worst_gap->second["robots"].get<int>(),
      1e3 * worst_pose->second["max_pose_error_vs_centralised_m"].get<double>(), worst_pose->first,
      worst_pose->second["robots"].get<int>());
}

StatusOr<std::string> FullModeTable(const std::string& data, int threads) {
  std::string t =
      "| input | robots | converged | sweeps rotation / pose / refine (coarse) | relative gap | "
      "max pose error vs "
      "centralised | MB sent | seconds | centralised seconds "
      "|\n|---|---:|---|---|---:|---:|---:|---:|---:|\n";
  std::vector<std::pair<std::string, json>> runs;
  for (const FullModeSet& set : kFullModeSets) {
    for (int robots : kTeamSizes) {
      BenchConsensusArgs args;
      args.input = fmt::format("{}/pgo3d_benchmarks/{}.g2o", data, set.file);
      args.robots = robots;
      args.information = set.repair ? "repair" : "strict";
      args.threads = threads;
      auto j = RunLogged(args);
      if (!j.ok()) return j.status();
      const std::string name = set.repair ? fmt::format("{} (repair)", set.file) : set.file;
      t += FullModeRow(name, *j);
      runs.emplace_back(name, std::move(*j));
    }
  }
  return t + "\n" + FullModeFindings(runs);
}

}  // namespace

int WriteConsensusDocs(const std::string& data_dir, int threads) {
  const BenchStart start = StartBench();
  const std::string data = data_dir.empty() ? SharedDataDir() : data_dir;
  if (data.empty()) {
    std::cerr << "cmap bench consensus: no shared data (../shared/data or --data-dir)\n";
    return 1;
  }
  auto dgs = DgsTable(data, threads);
  auto full = dgs.ok() ? FullModeTable(data, threads) : dgs.status();
  if (!full.ok()) {
    std::cerr << "cmap bench consensus: " << full.status().message() << "\n";
    return 1;
  }
  const std::string section = fmt::format(
      "## Distributed solver (in-process bus)\n\n"
      "DGS mode (`--mode dgs`: unit weights, flagged ordering, Gauss-Seidel, gamma 1), cost = 1/2 "
      "sum of squared "
      "chordal residuals as distributed-mapper reports it, on its blocks_world folders; each row "
      "is `cmap bench "
      "consensus --input ../shared/data/multirobot_distributed_mapper/blocks_world/<N>robots "
      "--mode dgs "
      "--rotation-tolerance T --pose-tolerance T --threads {0}`.\n\n{1}\n"
      "Full mode with the bench's defaults (file weights, stages 1-2 capped at 20 sweeps, coarse "
      "sweeps every "
      "2nd stage-3 sweep over 5-index chunks, refine gamma 1.8, stop at 1 mm / 1e-7), each pgo3d "
      "set split into "
      "contiguous robots; each row is `cmap bench consensus --input "
      "../shared/data/pgo3d_benchmarks/<set>.g2o "
      "--robots N --mode full --threads {0} [--information repair]`. Relative gap = (distributed "
      "chi2 - "
      "centralised chi2) / centralised chi2; pose error = largest translation difference from the "
      "centralised "
      "Ceres solution in the team's gauge; seconds are wall time of `RunTeam`.\n\n{2}\n{3}",
      threads, *dgs, *full, BenchFooter(start));
  std::cout << section;
  std::string error;
  if (!UpdateBenchmarksSection("bench-consensus", section, &error)) {
    std::cerr << "cmap bench consensus: " << error << "\n";
    return 1;
  }
  return 0;
}

}  // namespace cmap::cli

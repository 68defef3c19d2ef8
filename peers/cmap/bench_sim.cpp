// `cmap bench sim`: times `cmap sim` on a scenario (lunar_team by default) and, with
// --write-docs, records it in the "Simulation" section of docs/BENCHMARKS.md.
#include <fmt/format.h>

#include <cstdlib>
#include <iostream>
#include <memory>

#include "cmap/bench_record.h"
#include "cmap/commands.h"
#include "cmap/paths.h"
#include "common/clock.h"
#include "simulation/simulator.h"

namespace cmap::cli {
namespace {

struct BenchSimArgs {
  std::string scenario = "configs/scenarios/lunar_team.yaml";
  std::string out;
  int threads = 2;
  bool keep = false;
  bool write_docs = false;
};

std::string Report(const BenchSimArgs& args, const sim::Scenario& s,
                   const sim::SimulationSummary& r, double cpu_s, const BenchStart& start) {
  const double wall = r.world_s + r.scans_s;
  std::string text = fmt::format(
      "## Simulation\n\nScenario {}, {} ray-casting threads. Wall time of `cmap sim` including writing every "
      "scan; CPU is the process's user + system time; ray-cast times are per-thread CPU time without "
      "IO.\n\n"
      "| scenario | robots | scans | points/scan | rocks | world s | scans s | wall s | CPU s | "
      "lidar ms/scan | stereo ms/frame |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n"
      "| {} | {} | {} | {:.0f} | {} | {:.1f} | {:.1f} | **{:.1f}** | {:.1f} | {:.2f} | {:.2f} |\n\n"
      "| robot | frames | path m | odometry drift % (50/100 m segments) | endpoint drift % | "
      "detections |\n|---|---:|---:|---:|---:|---:|\n",
      args.scenario, args.threads, s.name, s.robots.size(), r.scans, r.mean_points_per_scan,
      r.num_rocks, r.world_s, r.scans_s, wall, cpu_s, r.ray_cast_ms_per_lidar_scan,
      r.ray_cast_ms_per_stereo_frame);
  for (const auto& robot : r.robots) {
    text += fmt::format("| {} | {} | {:.1f} | {:.2f} | {:.2f} | {} |\n", robot.name, robot.frames,
                        robot.path_length_m, robot.relative_drift_percent,
                        robot.endpoint_drift_percent, robot.detections);
  }
  return text + "\n" + BenchFooter(start);
}

// Written into every directory the command writes, so that a later run may
// clear that directory and no other.
constexpr char kMarker[] = ".cmap-bench-sim";

// --out, or a new temporary directory; an existing --out is used only when
// empty or an earlier output of this command (PrepareOutputDir).
StatusOr<OutputDir> BenchOutputDir(const BenchSimArgs& args, const std::string& scenario_name) {
  if (args.out.empty())
    return MakeTemporaryOutputDir("cmap_bench_sim_" + scenario_name + "_", kMarker);
  return PrepareOutputDir(args.out, kMarker);
}

int RunBenchSim(const BenchSimArgs& args) {
  auto scenario = sim::LoadScenario(args.scenario);
  if (!scenario.ok()) {
    std::cerr << "cmap bench sim: " << scenario.status().message() << "\n";
    return 1;
  }
  auto out = BenchOutputDir(args, scenario->name);
  if (!out.ok()) {
    std::cerr << "cmap bench sim: " << out.status().message() << "\n";
    return 1;
  }
  sim::SimulationOptions options;
  options.out_dir = out->path;
  options.num_threads = args.threads;
  const BenchStart start = StartBench();
  const double cpu0 = ProcessCpuSeconds();
  auto summary = sim::RunSimulation(*scenario, options);
  const double cpu_s = ProcessCpuSeconds() - cpu0;
  if (!args.keep) {
    if (const Status removed = RemoveOutputDir(*out, kMarker); !removed.ok()) {
      std::cerr << "cmap bench sim: " << removed.message() << "\n";
    }
  }
  if (!summary.ok()) {
    std::cerr << "cmap bench sim: " << summary.status().message() << "\n";
    return 1;
  }
  const std::string report = Report(args, *scenario, *summary, cpu_s, start);
  std::cout << report;
  std::string error;
  if (args.write_docs && !UpdateBenchmarksSection("bench-sim", report, &error)) {
    std::cerr << "cmap bench sim: " << error << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

void RegisterBenchSimCommand(CLI::App& bench, int& exit_code) {
  auto args = std::make_shared<BenchSimArgs>();
  CLI::App* cmd = bench.add_subcommand("sim", "Time `cmap sim` on a scenario (default lunar_team)");
  cmd->add_option("--scenario", args->scenario, "scenario YAML")->check(CLI::ExistingFile);
  cmd->add_option(
      "--out", args->out,
      "dataset directory: new, empty, or an earlier --out of this command, which is cleared "
      "(default: a new temporary one, removed unless --keep)");
  cmd->add_option("--threads", args->threads, "ray-casting threads")->check(CLI::Range(1, 256));
  cmd->add_flag("--keep", args->keep, "keep the dataset written");
  cmd->add_flag("--write-docs", args->write_docs, "record the result in docs/BENCHMARKS.md");
  cmd->callback([args, &exit_code] { exit_code = RunBenchSim(*args); });
}

}  // namespace cmap::cli

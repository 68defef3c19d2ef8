// `cmap sim`: runs a scenario (configs/scenarios/*.yaml) and writes a dataset
// (docs/DATASET.md), with progress on the terminal. Deterministic for a seed.
#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "cmap/commands.h"
#include "simulation/simulator.h"

namespace cmap::cli {
namespace {

struct SimArgs {
  std::string scenario;
  std::string out;
  std::optional<uint64_t> seed;
  std::optional<double> duration_s;
  int threads = 2;
};

// One line redrawn in place on a terminal; a line per 10 % otherwise (logs, CI).
void PrintProgress(const sim::SimulationProgress& p) {
  static int last_decile = -1;
  const double fraction = p.scans_total > 0 ? double(p.scans_done) / p.scans_total : 1.0;
  if (isatty(STDERR_FILENO)) {
    std::cerr << fmt::format("\r  scans {:5d}/{:5d} [{:<30}] {:5.1f} s", p.scans_done,
                             p.scans_total, std::string(size_t(30 * fraction), '#'), p.elapsed_s)
              << std::flush;
    if (p.scans_done == p.scans_total) std::cerr << "\n";
  } else if (int(10 * fraction) != last_decile) {
    last_decile = int(10 * fraction);
    std::cerr << fmt::format("  scans {}/{} ({:.0f} %), {:.1f} s\n", p.scans_done, p.scans_total,
                             100 * fraction, p.elapsed_s);
  }
}

void PrintSummary(const sim::SimulationSummary& s, const std::string& out) {
  std::cout << fmt::format(
      "wrote {} ({} scans, {:.0f} points/scan, {} rocks, {} craters) in "
      "{:.1f} s (world {:.1f} s)\n",
      out, s.scans, s.mean_points_per_scan, s.num_rocks, s.num_craters, s.world_s + s.scans_s,
      s.world_s);
  std::cout << fmt::format(
      "ray casting (thread CPU): {:.2f} ms per lidar scan, {:.2f} ms per stereo "
      "frame\n",
      s.ray_cast_ms_per_lidar_scan, s.ray_cast_ms_per_stereo_frame);
  std::cout << "| robot | frames | path m | drift % (50/100 m) | endpoint drift % | detections |\n";
  for (const auto& r : s.robots) {
    // Paths shorter than the 50 m segment have no relative drift.
    const std::string drift = std::isnan(r.relative_drift_percent)
                                  ? "n/a (path < 50 m)"
                                  : fmt::format("{:.2f}", r.relative_drift_percent);
    std::cout << fmt::format("| {} | {} | {:.1f} | {} | {:.2f} | {} |\n", r.name, r.frames,
                             r.path_length_m, drift, r.endpoint_drift_percent, r.detections);
  }
}

int RunSim(const SimArgs& args) {
  auto scenario = sim::LoadScenario(args.scenario);
  if (!scenario.ok()) {
    std::cerr << "cmap sim: " << scenario.status().message() << "\n";
    return 1;
  }
  if (args.seed) scenario->seed = *args.seed;
  if (args.duration_s) scenario->duration_s = *args.duration_s;
  sim::SimulationOptions options;
  options.out_dir = args.out;
  options.num_threads = args.threads;
  options.progress = PrintProgress;
  std::cerr << fmt::format("cmap sim: {} (seed {}, {} robots) -> {}\n", scenario->name,
                           scenario->seed, scenario->robots.size(), args.out);
  auto summary = sim::RunSimulation(*scenario, options);
  if (!summary.ok()) {
    std::cerr << "cmap sim: " << summary.status().message() << "\n";
    return 1;
  }
  PrintSummary(*summary, args.out);
  return 0;
}

}  // namespace

void RegisterSimCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<SimArgs>();
  CLI::App* cmd = app.add_subcommand("sim", "Simulate a multi-robot lunar scenario into a dataset");
  cmd->add_option("--scenario", args->scenario,
                  "scenario YAML, e.g. configs/scenarios/lunar_x.yaml")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "output dataset directory")->required();
  cmd->add_option("--seed", args->seed, "override the scenario's seed");
  cmd->add_option("--duration", args->duration_s,
                  "override duration_s (seconds), e.g. for a quick look")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--threads", args->threads, "ray-casting threads")->check(CLI::Range(1, 256));
  cmd->callback([args, &exit_code] { exit_code = RunSim(*args); });
}

}  // namespace cmap::cli

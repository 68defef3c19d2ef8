// `cmap bench swarm`: the whole system over DDS, one cmap-peer process per
// robot on this host (peers/swarm), as two generated blocks of
// docs/BENCHMARKS.md:
//   bench-dds  the back-end scenarios (blocks4, sphere2500_5) over DDS beside
//              the in-process bus, and the bytes per robot per topic;
//   team-run   lunar_team from simulation to consensus on several seeds: ATE
//              after optimisation against odometry, dead reckoning from the
//              true start and aligned like the estimate; and the team map of
//              each run (SwarmTeamMap), scored three ways;
//   bench-live lunar_team (the first seed) live (issue 17): every peer fed by
//              a cmap replay of its robot's ROS 2 topics, against the
//              offline team on the same data.
// Datasets are simulated into --work on first use (and reused while their
// seed marker matches); nothing outside --work is written or removed.
#include <fmt/format.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>

#include "cmap/bench_record.h"
#include "cmap/commands.h"
#include "cmap/paths.h"
#include "cmap/team_map.h"
#include "peers/swarm/launcher.h"
#include "simulation/simulator.h"

namespace cmap::cli {
namespace {

namespace fs = std::filesystem;
using peers::RobotReport;
using peers::SwarmResult;

struct BenchSwarmArgs {
  std::string part = "all";  // dds | team | all
  std::vector<std::uint64_t> seeds = {11, 12, 13};
  std::string work = "out/bench";
  std::string scenario_dir = "configs/scenarios";
  int sim_threads = 2;
  double live_rate = 10.0;  // --part live: the replays' multiple of real time
  bool write_docs = false;
};

// The marker that says a folder under --work holds this command's dataset of
// one seed; a folder without it is never overwritten.
constexpr const char* kMarker = ".cmap-bench-swarm-seed";

std::string Cell(const std::optional<double>& v, const char* format) {
  return v ? fmt::format(fmt::runtime(format), *v) : "-";
}

// A ratio of EvaluateTeam's (a fraction) as a percentage, "-" when absent.
std::string Percent(const std::optional<double>& ratio) {
  return ratio ? fmt::format("{:.1f} %", 100.0 * *ratio) : "-";
}

StatusOr<SwarmResult> Swarm(const std::string& scenario_path, const std::string& data,
                            const std::string& out, bool compare_in_process, double live_rate = 0.0) {
  auto scenario = peers::LoadSwarmScenario(scenario_path);
  if (!scenario.ok()) return scenario.status();
  peers::SwarmOptions options;
  options.live = live_rate > 0.0;
  options.live_rate = live_rate;
  options.replay_binary = SelfBinary();
  options.peer_binary = DefaultPeerBinary();
  options.data_override = data;
  options.out_dir = out;
  options.compare_in_process = compare_in_process;
  options.verbose = false;
  std::cerr << fmt::format("cmap bench swarm: {} -> {}\n", scenario->name, out) << std::flush;
  return peers::RunSwarm(*scenario, options);
}

// Every topic any robot sent bytes on, as columns, and a row per robot.
std::string BytesTable(const std::vector<std::pair<std::string, const SwarmResult*>>& runs) {
  std::set<std::string> topics;
  for (const auto& [name, r] : runs)
    for (const RobotReport& x : r->robots)
      for (const auto& [topic, stats] : x.topics)
        if (stats.bytes_sent > 0) topics.insert(topic);
  std::string t = "| run, robot |", rule = "|---|";
  for (const std::string& topic : topics) t += " " + topic + " |", rule += "---:|";
  t += " total |\n" + rule + "---:|\n";
  for (const auto& [name, r] : runs) {
    for (const RobotReport& x : r->robots) {
      t += fmt::format("| {} {} |", name, x.name);
      for (const std::string& topic : topics) {
        const auto it = x.topics.find(topic);
        t += fmt::format(" {} |", it == x.topics.end() ? 0 : it->second.bytes_sent);
      }
      t += fmt::format(" {} |\n", x.bytes_sent);
    }
  }
  return t;
}

StatusOr<std::string> DdsSection(const BenchSwarmArgs& args) {
  const BenchStart start = StartBench();
  std::string t =
      "| scenario | converged | over DDS: to settled / last round s | in-process bus s | chi2 DDS "
      "/ in-process "
      "| relative difference | gap to centralised |\n|---|---|---:|---:|---:|---:|---:|\n";
  std::vector<SwarmResult> results;
  for (const char* name : {"blocks4", "sphere2500_5"}) {
    auto r = Swarm(fmt::format("{}/{}.yaml", args.scenario_dir, name), "",
                   (fs::path(args.work) / "dds" / name).string(), true);
    if (!r.ok()) return r.status();
    if (!r->in_process) return Internal(fmt::format("{}: no in-process comparison", name));
    t += fmt::format(
        "| {} | {} | {:.2f} / {:.2f} | {:.2f} | {:.10g} / {:.10g} | {:.1e} | {:.1e} |\n", name,
        r->converged ? "yes" : "**no**", r->seconds, r->round_seconds, r->in_process->wall_s,
        r->final_chi2, r->in_process->chi2, r->in_process->relative_difference, r->relative_gap);
    results.push_back(std::move(*r));
  }
  std::vector<std::pair<std::string, const SwarmResult*>> runs;
  for (const SwarmResult& r : results) runs.emplace_back(r.scenario, &r);
  return fmt::format(
      "## DDS against the in-process bus\n\n"
      "One `cmap-peer` per robot over loopback UDP with the shipped peer configs "
      "(`configs/peers`), the same "
      "team also run on the in-process bus (`cmap swarm --scenario configs/scenarios/<name>.yaml "
      "--compare-in-process`, as this command runs it). Seconds to settled run from the first "
      "peer's launch "
      "(process start and discovery included); the last round is the longest final round a peer "
      "timed.\n\n{}\n"
      "Bytes sent per robot per topic (serialised samples, without RTPS/UDP headers):\n\n{}\n{}",
      t, BytesTable(runs), BenchFooter(start));
}

// The seed's dataset under --work, simulated unless this command already
// wrote it with the same seed.
StatusOr<std::string> Dataset(const BenchSwarmArgs& args, std::uint64_t seed) {
  const fs::path folder = fs::path(args.work) / fmt::format("lunar_team_s{}", seed);
  const fs::path dataset = folder / "dataset", marker = folder / kMarker;
  std::string recorded;
  if (std::ifstream in(marker); in) std::getline(in, recorded);
  if (recorded == std::to_string(seed) && fs::exists(dataset / "dataset.yaml"))
    return dataset.string();
  std::error_code ec;
  if (fs::exists(folder) && !fs::is_empty(folder, ec) && !fs::exists(marker)) {
    return FailedPrecondition(
        fmt::format("{} exists and was not written by cmap bench swarm (no {}); "
                    "give another --work or remove it yourself",
                    folder.string(), kMarker));
  }
  fs::remove_all(dataset, ec);  // ours (the marker says so), of another seed or unfinished
  fs::create_directories(folder, ec);
  if (ec) return IoError(fmt::format("cannot create {}: {}", folder.string(), ec.message()));
  auto scenario = sim::LoadScenario(args.scenario_dir + "/lunar_team.yaml");
  if (!scenario.ok()) return scenario.status();
  scenario->seed = seed;
  std::ofstream(marker) << "unfinished\n";
  sim::SimulationOptions options;
  options.out_dir = dataset.string();
  options.num_threads = args.sim_threads;
  std::cerr << fmt::format("cmap bench swarm: simulating lunar_team seed {} -> {}\n", seed,
                           dataset.string())
            << std::flush;
  auto summary = sim::RunSimulation(*scenario, options);
  if (!summary.ok()) return summary.status();
  std::ofstream(marker) << seed << "\n";
  return dataset.string();
}

std::string TeamRow(std::uint64_t seed, const SwarmResult& r) {
  std::string row = fmt::format("| {} | {} | {:.1f} | {:.1e} |", seed,
                                r.converged ? "yes" : "**no**", r.seconds, r.relative_gap);
  std::string loops;
  for (const RobotReport& x : r.robots) {
    row += fmt::format(" {} / {} m = **{}** ({} aligned) |", Cell(x.ate_m, "{:.3f}"),
                       Cell(x.ate_odometry_m, "{:.3f}"), Percent(x.ate_ratio),
                       Percent(x.ate_ratio_aligned));
    loops += fmt::format("{}{}", loops.empty() ? "" : " / ", x.loop_closures);
  }
  std::string found;
  for (const RobotReport& x : r.robots)
    found += fmt::format("{}{}", found.empty() ? "" : " / ", x.separators_found);
  return row + fmt::format(" {} | {} |\n", loops, found);
}

// Computed from the rows: the worst ratio of each kind, and against the
// issue-6 target of 25 % of dead reckoning.
std::string TeamFindings(const std::vector<std::pair<std::uint64_t, SwarmResult>>& runs) {
  double worst = 0.0, worst_aligned = 0.0;
  std::string at, at_aligned;
  int met = 0, robots = 0;
  for (const auto& [seed, r] : runs) {
    for (const RobotReport& x : r.robots) {
      if (!x.ate_ratio) continue;
      ++robots;
      met += *x.ate_ratio <= 0.25;
      if (*x.ate_ratio > worst) worst = *x.ate_ratio, at = fmt::format("{}, seed {}", x.name, seed);
      if (x.ate_ratio_aligned && *x.ate_ratio_aligned > worst_aligned) {
        worst_aligned = *x.ate_ratio_aligned;
        at_aligned = fmt::format("{}, seed {}", x.name, seed);
      }
    }
  }
  const std::string aligned =
      at_aligned.empty() ? "no ratio against aligned odometry"
                         : fmt::format("{:.1f} % ({}) against aligned odometry", 100 * worst_aligned, at_aligned);
  return fmt::format(
      "{} of {} robot runs end at or below 25 % of their dead-reckoning ATE; the largest ratio is {:.1f} % ({}) "
      "against dead reckoning and {}.\n",
      met, robots, 100 * worst, at, aligned);
}

// One seed's team map row: cmap swarm's `map` object (SwarmTeamMap).
std::string MapRow(std::uint64_t seed, const nlohmann::json& m) {
  auto figure = [&](const char* field, const char* set, const char* format) {
    const auto it = m.find(field);
    if (it == m.end() || !it->contains(set) || (*it)[set].is_null()) return std::string("-");
    return fmt::format(fmt::runtime(format), (*it)[set].get<double>());
  };
  const auto rmse = m.find("elevation_rmse_m");
  std::string ratio = "-";
  if (rmse != m.end() && rmse->contains("optimised_poses") && rmse->contains("ground_truth_poses"))
    ratio = fmt::format("{:.2f}", (*rmse)["optimised_poses"].get<double>() / (*rmse)["ground_truth_poses"].get<double>());
  return fmt::format("| {} | {} | {} | {:.1f} | {} / {} / {} | {} | {} | {} / {} / {} | {:.2f} |\n", seed,
                     m.value("voxels", 0), m.value("elevation_cells", 0),
                     m.value("chunk_bytes_total", 0.0) / 1e6, figure("elevation_rmse_m", "ground_truth_poses", "{:.3f}"),
                     figure("elevation_rmse_m", "odometry_poses", "{:.3f}"),
                     figure("elevation_rmse_m", "optimised_poses", "{:.3f}"), ratio,
                     figure("elevation_coverage", "optimised_poses", "{:.2f}"),
                     figure("box_size_error_m", "ground_truth_poses", "{:.3f}"),
                     figure("box_size_error_m", "odometry_poses", "{:.3f}"),
                     figure("box_size_error_m", "optimised_poses", "{:.3f}"), m.value("replace_seconds", 0.0));
}

std::string MapTable(const std::vector<std::pair<std::uint64_t, nlohmann::json>>& maps) {
  std::string t =
      "| seed | voxels | elevation cells | chunk MB sent | elevation RMSE (m): truth / odometry / optimised poses "
      "| optimised / truth | coverage | box size error (m): truth / odometry / optimised | re-placing (s) |\n"
      "|---:|---:|---:|---:|---|---:|---:|---|---:|\n";
  for (const auto& [seed, m] : maps) t += MapRow(seed, m);
  return t;
}

StatusOr<std::string> TeamSection(const BenchSwarmArgs& args) {
  const BenchStart start = StartBench();
  auto scenario = peers::LoadSwarmScenario(args.scenario_dir + "/lunar_team.yaml");
  if (!scenario.ok()) return scenario.status();
  std::vector<std::pair<std::uint64_t, SwarmResult>> runs;
  std::vector<std::pair<std::uint64_t, nlohmann::json>> maps;
  for (std::uint64_t seed : args.seeds) {
    auto data = Dataset(args, seed);
    if (!data.ok()) return data.status();
    const std::string out = (fs::path(args.work) / fmt::format("lunar_team_s{}", seed) / "swarm").string();
    auto r = Swarm(args.scenario_dir + "/lunar_team.yaml", *data, out, false);
    if (!r.ok()) return r.status();
    auto m = SwarmTeamMap(*data, *scenario, out, *r);
    if (!m.ok()) return m.status();
    runs.emplace_back(seed, std::move(*r));
    maps.emplace_back(seed, std::move(*m));
  }
  if (runs.empty()) return InvalidArgument("no --seeds");
  std::string header = "| seed | converged | seconds | gap |", rule = "|---:|---|---:|---:|";
  for (const RobotReport& x : runs.front().second.robots)
    header += " " + x.name + " |", rule += "---|";
  std::string t = header + " loop closures | separators found |\n" + rule + "---|---|\n";
  for (const auto& [seed, r] : runs) t += TeamRow(seed, r);
  return fmt::format(
      "## Team run: lunar_team, front end to consensus\n\n"
      "The whole system on the simulated team (`configs/scenarios/lunar_team.yaml` simulated with "
      "each seed; 3 "
      "rovers), one `cmap-peer` per rover over DDS with the shipped `configs/peers/reu*.yaml` and "
      "`configs/mapping/{{lidar,stereo}}.yaml` (`cmap swarm --scenario "
      "configs/scenarios/lunar_team.yaml --data "
      "DATASET`, as this command runs it). Each robot's cell: ATE after optimisation / odometry "
      "ATE = ratio. The "
      "team estimate is aligned onto ground truth with one SE(3) transform for the whole team; the "
      "odometry ATE "
      "is dead reckoning from the true start pose, not aligned (the ratio in bold); \"aligned\" is "
      "the ratio "
      "against that robot's odometry aligned onto ground truth with its own SE(3) transform "
      "(`src/evaluation/team_accuracy.h`).\n\n{}\n{}\n"
      "The team map of each run (`cmap swarm`'s `map` object: built in one process at the peers' final "
      "estimates from the same chunks the peers exchanged, with their `map:` options, as each peer builds it over "
      "DDS; the elevation over cells seen in all three maps, against the simulator's terrain; the reference box "
      "fitted in the cloud against the true box, largest side error; re-placing: the voxel map from odometry to "
      "optimised poses, one thread):\n\n{}\n"
      "Bytes sent per robot per topic, seed {}:\n\n{}\n{}",
      t, TeamFindings(runs), MapTable(maps), runs.front().first,
      BytesTable({{fmt::format("s{}", runs.front().first), &runs.front().second}}),
      BenchFooter(start));
}

// One robot of the live comparison: offline and live ATE ratios, their
// difference in percentage points, and what became of the live scans.
std::string LiveRow(const RobotReport& o, const RobotReport& l, double* worst_pp) {
  std::string diff = "-";
  if (o.ate_ratio && l.ate_ratio) {
    const double pp = 100.0 * (*l.ate_ratio - *o.ate_ratio);
    *worst_pp = std::max(*worst_pp, std::abs(pp));
    diff = fmt::format("{:+.1f}", pp);
  }
  return fmt::format("| {} | {} / {} m = {} | {} / {} m = {} | {} | {} / {} | {} / {} | {} / {} / {} |\n", o.name,
                     Cell(o.ate_m, "{:.3f}"), Cell(o.ate_odometry_m, "{:.3f}"), Percent(o.ate_ratio),
                     Cell(l.ate_m, "{:.3f}"), Cell(l.ate_odometry_m, "{:.3f}"), Percent(l.ate_ratio), diff, o.poses,
                     l.poses, o.loop_closures, l.loop_closures, l.scans_used, l.scans_between_keyframes,
                     l.scans_dropped);
}

StatusOr<std::string> LiveSection(const BenchSwarmArgs& args) {
  const BenchStart start = StartBench();
  if (args.seeds.empty()) return InvalidArgument("no --seeds");
  const std::uint64_t seed = args.seeds.front();
  auto data = Dataset(args, seed);
  if (!data.ok()) return data.status();
  const fs::path folder = fs::path(args.work) / fmt::format("lunar_team_s{}", seed);
  const std::string scenario = args.scenario_dir + "/lunar_team.yaml";
  auto offline = Swarm(scenario, *data, (folder / "live_offline").string(), false);
  if (!offline.ok()) return offline.status();
  auto live = Swarm(scenario, *data, (folder / "live").string(), false, args.live_rate);
  if (!live.ok()) return live.status();
  if (live->robots.size() != offline->robots.size()) return Internal("the live and offline teams differ");
  auto simulated = sim::LoadScenario(scenario);
  if (!simulated.ok()) return simulated.status();
  std::string t =
      "| robot | offline: ATE / odometry ATE | live: ATE / odometry ATE | live - offline (pp) | poses | "
      "loop closures | live scans used / between keyframes / dropped |\n|---|---|---|---:|---:|---:|---|\n";
  double worst_pp = 0.0;
  for (std::size_t i = 0; i < live->robots.size(); ++i) t += LiveRow(offline->robots[i], live->robots[i], &worst_pp);
  return fmt::format(
      "## Live: lunar_team from ROS 2 topics\n\n"
      "Seed {0}: the offline team (`cmap swarm --scenario configs/scenarios/lunar_team.yaml --data DATASET`) and "
      "the same data live (`... --live --rate {1:g}`: every `cmap-peer --live` fed by a `cmap replay` of its "
      "robot at {1:g}x real time on the same host, `docs/ROS2.md`), as `cmap bench swarm --part live` runs them. "
      "Offline converged: {2} after {3:.1f} s; live: {4} after {5:.1f} s (the replays take {6:.0f} s of that).\n\n{7}\n"
      "The largest difference is {8:.1f} percentage points of the odometry ATE ({9} the issue's 2).\n\n{10}",
      seed, args.live_rate, offline->converged ? "yes" : "**no**", offline->seconds, live->converged ? "yes" : "**no**",
      live->seconds, simulated->duration_s / args.live_rate, t, worst_pp, worst_pp <= 2.0 ? "within" : "**over**", BenchFooter(start));
}

int Write(const std::string& block, const StatusOr<std::string>& section, bool write_docs) {
  if (!section.ok()) {
    std::cerr << "cmap bench swarm: " << section.status().message() << "\n";
    return 1;
  }
  std::cout << *section << std::flush;
  std::string error;
  if (write_docs && !UpdateBenchmarksSection(block, *section, &error)) {
    std::cerr << "cmap bench swarm: " << error << "\n";
    return 1;
  }
  return 0;
}

int RunBenchSwarm(const BenchSwarmArgs& args) {
  if (args.part == "dds" || args.part == "all") {
    if (const int code = Write("bench-dds", DdsSection(args), args.write_docs)) return code;
  }
  if (args.part == "team" || args.part == "all") {
    if (const int code = Write("team-run", TeamSection(args), args.write_docs)) return code;
  }
  if (args.part == "live" || args.part == "all") {
    if (const int code = Write("bench-live", LiveSection(args), args.write_docs)) return code;
  }
  return 0;
}

}  // namespace

void RegisterBenchSwarmCommand(CLI::App& bench, int& exit_code) {
  auto args = std::make_shared<BenchSwarmArgs>();
  CLI::App* cmd =
      bench.add_subcommand("swarm", "The team over DDS: back-end scenarios and lunar_team seeds");
  cmd->add_option("--part", args->part, "dds | team | live | all")
      ->check(CLI::IsMember({"dds", "team", "live", "all"}));
  cmd->add_option("--live-rate", args->live_rate, "--part live: the replays' multiple of real time")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--seeds", args->seeds, "lunar_team seeds to simulate and run")->delimiter(',');
  cmd->add_option("--work", args->work,
                  "datasets and peer outputs (only folders this command made are replaced)");
  cmd->add_option("--scenarios", args->scenario_dir, "folder of the scenario files");
  cmd->add_option("--sim-threads", args->sim_threads, "ray-casting threads when simulating")
      ->check(CLI::Range(1, 256));
  cmd->add_flag("--write-docs", args->write_docs, "record the tables in docs/BENCHMARKS.md");
  cmd->callback([args, &exit_code] { exit_code = RunBenchSwarm(*args); });
}

}  // namespace cmap::cli

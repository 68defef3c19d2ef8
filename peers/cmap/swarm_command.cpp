// `cmap swarm --scenario FILE`: one cmap-peer process per robot on this
// host over DDS (loopback, one domain), a fault schedule, and the team's
// result against the centralised optimum as a table or one JSON object.
// OUT/summary.json records the run for `cmap report --run OUT`.
// Exit codes: 0 converged, 1 not converged or a runtime failure, 2 usage.
#include <fmt/format.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <iostream>

#include "cmap/commands.h"
#include "cmap/paths.h"
#include "cmap/team_map.h"
#include "peers/swarm/launcher.h"
#include "report/run_summary.h"

namespace cmap::cli {
namespace {

struct SwarmArgs {
  std::string scenario;
  std::string data;
  std::string out;
  std::string peer_binary;
  std::vector<std::string> kills, pauses, restarts, fresh_restarts, losses, partitions;
  bool netns = false;
  bool secure = false;
  bool live = false;
  bool ros2 = false;
  bool no_multicast = false;
  double timeout_s = 0.0;
  int domain = -1;
  bool json = false;
  bool in_process = false;
  bool map = true;
  double rate = -1.0;     // < 0: the peer configs' loop.playback_rate
  double epoch_s = -1.0;  // <= 0: the peer configs' loop.online_epoch_s
};

// Set by SIGINT/SIGTERM so the launcher still stops every peer it started;
// a signal handler can reach nothing else.
std::atomic<bool> g_interrupted{false};

void OnSignal(int) { g_interrupted = true; }

void InstallSignalHandlers() {
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}


Status AddFaults(peers::Fault::Kind kind, const std::vector<std::string>& texts,
                 std::vector<peers::Fault>* faults) {
  for (const auto& t : texts) {
    auto f = peers::ParseFault(kind, t);
    if (!f.ok()) return f.status();
    faults->push_back(*f);
  }
  return Status::Ok();
}

bool IsRecording(const std::string& data_dir) {
  return !data_dir.empty() && std::filesystem::exists(std::filesystem::path(data_dir) / "dataset.yaml");
}

// OUT/summary.json for `cmap report --run OUT` (report/run_summary.h). A
// robot with a separator is in the team's frame, as the swarm evaluation has it.
Status WriteSummary(const std::string& out_dir, const std::string& data_dir,
                    const peers::SwarmResult& result) {
  report::RunSummary summary;
  summary.command = "swarm";
  summary.dataset = IsRecording(data_dir) ? std::filesystem::absolute(data_dir).lexically_normal().string() : "";
  for (const peers::RobotReport& r : result.robots) {
    summary.robots.push_back({r.name, r.robot, r.name + "/estimate.tum", r.keyframe_period_s,
                              r.separators > 0, r.separators, r.loop_closures, r.bytes_sent});
  }
  return report::WriteRunSummary((std::filesystem::path(out_dir) / "summary.json").string(), summary);
}

// Two lines under the swarm table: the map's size and its scores.
std::string MapLines(const nlohmann::json& m) {
  auto figure = [&](const char* field, const char* set) {
    const auto it = m.find(field);
    if (it == m.end() || !it->contains(set) || (*it)[set].is_null()) return std::string("-");
    return fmt::format("{:.3f}", (*it)[set].get<double>());
  };
  return fmt::format(
      "team map (in process at the peers' estimates): {} voxels, {} elevation cells, {} chunk bytes\n"
      "elevation RMSE [m] ground truth / odometry / optimised poses: {} / {} / {}; "
      "box size error [m] odometry / optimised: {} / {}\n",
      m.value("voxels", 0), m.value("elevation_cells", 0), m.value("chunk_bytes_total", 0),
      figure("elevation_rmse_m", "ground_truth_poses"), figure("elevation_rmse_m", "odometry_poses"),
      figure("elevation_rmse_m", "optimised_poses"), figure("box_size_error_m", "odometry_poses"),
      figure("box_size_error_m", "optimised_poses"));
}

int RunSwarmCommand(const SwarmArgs& args) {
  auto scenario = peers::LoadSwarmScenario(args.scenario);
  if (!scenario.ok()) {
    std::cerr << "cmap swarm: " << scenario.status().ToString() << "\n";
    return 2;
  }
  peers::SwarmOptions options;
  options.peer_binary = args.peer_binary.empty() ? DefaultPeerBinary() : args.peer_binary;
  options.data_override = args.data;
  options.out_dir = args.out.empty() ? "out/swarm/" + scenario->name : args.out;
  options.domain_id = args.domain;
  options.timeout_s = args.timeout_s;
  options.compare_in_process = args.in_process;
  options.playback_rate = args.live ? -1.0 : args.rate;  // live: the replays' pace, not the peers'
  options.online_epoch_s = args.epoch_s;
  options.live = args.live;
  options.live_rate = args.rate > 0.0 ? args.rate : 1.0;
  options.replay_binary = SelfBinary();
  options.ros2_outputs = args.ros2;
  options.verbose = !args.json;
  options.netns = args.netns;
  options.secure = args.secure;
  options.no_multicast = args.no_multicast;
  options.interrupted = &g_interrupted;
  InstallSignalHandlers();
  for (const Status& s : {AddFaults(peers::Fault::Kind::kKill, args.kills, &options.faults),
                          AddFaults(peers::Fault::Kind::kPause, args.pauses, &options.faults),
                          AddFaults(peers::Fault::Kind::kRestart, args.restarts, &options.faults),
                          AddFaults(peers::Fault::Kind::kRestartFresh, args.fresh_restarts, &options.faults),
                          AddFaults(peers::Fault::Kind::kLoss, args.losses, &options.faults),
                          AddFaults(peers::Fault::Kind::kPartition, args.partitions, &options.faults)}) {
    if (!s.ok()) {
      std::cerr << "cmap swarm: " << s.message() << "\n";
      return 2;
    }
  }
  auto result = peers::RunSwarm(*scenario, options);
  if (!result.ok()) {
    std::cerr << "cmap swarm: " << result.status().ToString() << "\n";
    return 1;
  }
  const std::string data_dir = args.data.empty() ? scenario->dataset : args.data;
  if (Status s = WriteSummary(options.out_dir, data_dir, *result); !s.ok()) {
    std::cerr << "cmap swarm: " << s.ToString() << "\n";
    return 1;
  }
  std::optional<nlohmann::json> team_map;
  if (args.map && IsRecording(data_dir) && !result->robots.empty()) {
    auto m = SwarmTeamMap(data_dir, *scenario, options.out_dir, *result);
    if (!m.ok()) {
      std::cerr << "cmap swarm: team map: " << m.status().ToString() << "\n";
      return 1;
    }
    team_map = std::move(*m);
  }
  if (args.json) {
    nlohmann::json j = nlohmann::json::parse(peers::SwarmResultToJson(*result));
    if (team_map) j["map"] = *team_map;
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << peers::SwarmResultToTable(*result) << (team_map ? MapLines(*team_map) : "");
  }
  return result->converged ? 0 : 1;
}

}  // namespace

void RegisterSwarmCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<SwarmArgs>();
  CLI::App* cmd = app.add_subcommand("swarm", "Run one cmap-peer per robot over DDS on this host");
  cmd->add_option("--scenario", args->scenario, "configs/scenarios/<name>.yaml")->required();
  cmd->add_option("--data", args->data, "a recording (cmap sim output), a multi-robot g2o folder or a single g2o file (overrides the scenario)");
  cmd->add_option("--out", args->out, "outputs and logs of every peer (default out/swarm/<name>)");
  cmd->add_option("--kill", args->kills, "SIGKILL a peer: ROBOT@SECONDS");
  cmd->add_option("--pause", args->pauses, "SIGSTOP/SIGCONT a peer: ROBOT@SECONDS:DURATION");
  cmd->add_option("--restart", args->restarts, "(re)start a peer with its state: ROBOT@SECONDS");
  cmd->add_option("--restart-fresh", args->fresh_restarts,
                  "(re)start a peer without its state, as on a replaced computer: ROBOT@SECONDS");
  cmd->add_option("--loss", args->losses,
                  "drop this share of the packets on every link (needs --netns): PERCENT%[@SECONDS:DURATION]");
  cmd->add_option("--partition", args->partitions,
                  "cut the team apart, then heal (needs --netns): ROBOT,ROBOT|ROBOT,ROBOT@SECONDS:DURATION");
  cmd->add_flag("--secure", args->secure,
                "DDS Security: make a keystore for the team in OUT/keystore (as cmap keys) and run every "
                "peer with it");
  cmd->add_flag("--live", args->live,
                "each peer fed live by its robot's ROS 2 topics, which a `cmap replay` of the recording "
                "publishes at --rate times real time (default 1): cmap-peer --live beside each replay");
  cmd->add_flag("--ros2", args->ros2,
                "every peer publishes its path, map -> odom and the team map as ROS 2 topics (cmap-peer --ros2), "
                "for rviz2 on the same domain");
  cmd->add_flag("--netns", args->netns,
                "each peer in a network namespace of its own, on a bridge, speaking only through its "
                "interface, as on separate hosts (root; iproute2, nftables)");
  cmd->add_flag("--no-multicast", args->no_multicast,
                "with --netns: multicast dropped, peers discover each other by unicast initial peers");
  cmd->add_option("--timeout", args->timeout_s, "seconds before giving up (default: the scenario's)");
  cmd->add_option("--domain", args->domain, "DDS domain 0..232 (default: the scenario's or per-pid)");
  cmd->add_option("--peer-binary", args->peer_binary, "cmap-peer to run (default: beside cmap)");
  cmd->add_option("--rate", args->rate,
                  "play each recording back at this multiple of real time, matching and optimising as it goes "
                  "(online mode; default: the peer configs', offline)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--epoch", args->epoch_s, "online mode: seconds of recording between rounds (default: the peer configs')")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--json", args->json, "print one JSON object");
  cmd->add_flag("--no-map{false}", args->map,
                "on a recording, skip building and scoring the team map at the peers' estimates (OUT/map/)");
  cmd->add_flag("--compare-in-process", args->in_process,
                "also run the team on the in-process bus and compare");
  cmd->callback([args, &exit_code] { exit_code = RunSwarmCommand(*args); });
}

}  // namespace cmap::cli

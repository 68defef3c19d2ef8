// `cmap swarm --scenario FILE`: one cmap-peer process per robot on this
// host over DDS (loopback, one domain), a fault schedule, and the team's
// result against the centralised optimum as a table or one JSON object.
// OUT/summary.json records the run for `cmap report --run OUT`.
// Exit codes: 0 converged, 1 not converged or a runtime failure, 2 usage.
#include <atomic>
#include <csignal>
#include <filesystem>
#include <iostream>

#include "cmap/commands.h"
#include "cmap/paths.h"
#include "peers/swarm/launcher.h"
#include "report/run_summary.h"

namespace cmap::cli {
namespace {

struct SwarmArgs {
  std::string scenario;
  std::string data;
  std::string out;
  std::string peer_binary;
  std::vector<std::string> kills, pauses, restarts;
  double timeout_s = 0.0;
  int domain = -1;
  bool json = false;
  bool in_process = false;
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

// OUT/summary.json for `cmap report --run OUT` (report/run_summary.h). A
// robot with a separator is in the team's frame, as the swarm evaluation has it.
Status WriteSummary(const std::string& out_dir, const std::string& data_dir,
                    const peers::SwarmResult& result) {
  report::RunSummary summary;
  summary.command = "swarm";
  const bool recording = !data_dir.empty() && std::filesystem::exists(std::filesystem::path(data_dir) / "dataset.yaml");
  summary.dataset = recording ? std::filesystem::absolute(data_dir).lexically_normal().string() : "";
  for (const peers::RobotReport& r : result.robots) {
    summary.robots.push_back({r.name, r.robot, r.name + "/estimate.tum", r.keyframe_period_s,
                              r.separators > 0, r.separators, r.loop_closures, r.bytes_sent});
  }
  return report::WriteRunSummary((std::filesystem::path(out_dir) / "summary.json").string(), summary);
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
  options.playback_rate = args.rate;
  options.online_epoch_s = args.epoch_s;
  options.verbose = !args.json;
  options.interrupted = &g_interrupted;
  InstallSignalHandlers();
  for (const Status& s : {AddFaults(peers::Fault::Kind::kKill, args.kills, &options.faults),
                          AddFaults(peers::Fault::Kind::kPause, args.pauses, &options.faults),
                          AddFaults(peers::Fault::Kind::kRestart, args.restarts, &options.faults)}) {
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
  if (Status s = WriteSummary(options.out_dir, args.data.empty() ? scenario->dataset : args.data, *result); !s.ok()) {
    std::cerr << "cmap swarm: " << s.ToString() << "\n";
    return 1;
  }
  std::cout << (args.json ? peers::SwarmResultToJson(*result) : peers::SwarmResultToTable(*result));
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
  cmd->add_flag("--compare-in-process", args->in_process,
                "also run the team on the in-process bus and compare");
  cmd->callback([args, &exit_code] { exit_code = RunSwarmCommand(*args); });
}

}  // namespace cmap::cli

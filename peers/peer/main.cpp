// cmap-peer: the process every robot runs. One consensus agent over DDS;
// see peers/peer/peer.h for what it does and peer_config.h for its
// configuration. Exit codes: 0 clean stop (SIGINT/SIGTERM) or
// --print-config, 1 runtime failure, 2 usage or configuration error.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <iostream>

#include "common/heap.h"
#include "peers/peer/peer.h"

namespace {

// The one piece of global state: a signal handler can reach nothing else.
std::atomic<bool> g_stop{false};

void OnSignal(int) { g_stop = true; }

void InstallSignalHandlers() {
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  InstallSignalHandlers();  // first: a stop may come while the front end runs in Create
  cmap::KeepFreedMemoryInTheHeap();  // the agent's local solves, as in cmap
  CLI::App app{"cmap-peer: one robot's decentralised mapping peer over DDS"};
  std::string config_path, data, out;
  int domain = -1;
  double rate = -1.0, epoch = -1.0;
  bool loopback = false, print_config = false;
  app.add_option("--config", config_path, "configs/peers/<robot>.yaml")->required();
  app.add_option("--data", data,
                 "a recording (a folder with dataset.yaml; overrides data.dataset) or a multi-robot "
                 "g2o folder (overrides data.g2o_folder)");
  app.add_option("--out", out, "output directory (overrides output.dir)");
  app.add_option("--domain", domain, "DDS domain id 0..232 (overrides dds.domain_id)");
  app.add_option("--rate", rate,
                 "play a recording back at this multiple of real time, matching and optimising as it "
                 "goes (online mode; overrides loop.playback_rate; 0: offline)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--epoch", epoch, "online mode: seconds of recording between rounds (overrides loop.online_epoch_s)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--loopback", loopback, "DDS over 127.0.0.1 only (sets dds.loopback_only)");
  std::string interface_address;
  std::vector<std::string> initial_peers;
  app.add_option("--interface", interface_address, "DDS over this IPv4 address only (sets dds.interface)");
  app.add_option("--initial-peers", initial_peers,
                 "IPv4 addresses to announce to by unicast, for links without multicast (adds to dds.initial_peers)");
  std::string keystore;
  app.add_option("--keystore", keystore,
                 "DDS Security with this keystore (made by cmap keys; sets security.keystore)");
  app.add_flag("--print-config", print_config, "print the effective configuration and exit");
  bool live = false;
  app.add_flag("--live", live,
               "take the robot's data from its ROS 2 topics (rt/<robot>/points, odom, detections, tf_static) "
               "as they arrive instead of its recording; --data still names the dataset whose dataset.yaml and "
               "calib.yaml describe the team (sets live.enabled)");
  bool ros2 = false;
  app.add_flag("--ros2", ros2,
               "publish the estimate and the team map as ROS 2 topics for rviz2 (/<robot>/path, /tf, "
               "/<robot>/map_cloud, /<robot>/elevation_cloud; sets ros2.enabled)");
  bool fresh = false;
  app.add_flag("--fresh", fresh, "start from the data even when --out holds a state (which is then overwritten)");
  int false_team_matches = 0;
  app.add_option("--false-team-matches", false_team_matches,
                 "fault injection: add N false team matches to this robot's own, to test outlier rejection")
      ->check(CLI::Range(0, 100000));
  CLI11_PARSE(app, argc, argv);

  auto config = cmap::peers::LoadPeerConfig(config_path);
  if (!config.ok()) {
    std::cerr << config.status().ToString() << "\n";
    return 2;
  }
  if (!data.empty()) {
    const bool recording = std::filesystem::exists(std::filesystem::path(data) / "dataset.yaml");
    config->dataset = recording ? data : "";
    config->g2o_folder = recording ? "" : data;
  }
  if (!out.empty()) config->output_dir = out;
  if (domain >= 0) config->dds.domain_id = domain;
  if (loopback) config->dds.loopback_only = true;
  config->fresh = fresh;
  config->false_team_matches = false_team_matches;
  if (live) config->live.enabled = true;
  if (ros2) config->ros2.enabled = true;
  if (!interface_address.empty()) config->dds.interface_address = interface_address;
  if (!keystore.empty()) config->dds.keystore = keystore;
  config->dds.initial_peers.insert(config->dds.initial_peers.end(), initial_peers.begin(), initial_peers.end());
  if (rate >= 0.0) config->loop.playback_rate = rate;
  if (epoch > 0.0) config->loop.online_epoch_s = epoch;
  if (std::string why; !config->IsValid(&why)) {
    std::cerr << "INVALID_ARGUMENT: " << why << "\n";
    return 2;
  }
  if (print_config) {
    std::cout << cmap::peers::PeerConfigToYaml(*config);
    return 0;
  }

  spdlog::set_pattern(fmt::format("[%H:%M:%S.%e] [{}] [%l] %v", config->robot_name));
  auto peer = cmap::peers::Peer::Create(*config, &g_stop);
  if (!peer.ok() && peer.status().code() == cmap::StatusCode::kCancelled) {
    spdlog::info("{}", peer.status().message());
    return 0;
  }
  if (!peer.ok()) {
    spdlog::error("{}", peer.status().ToString());
    return 1;
  }
  if (cmap::Status s = (*peer)->Run(g_stop); !s.ok()) {
    spdlog::error("{}", s.ToString());
    return 1;
  }
  return 0;
}

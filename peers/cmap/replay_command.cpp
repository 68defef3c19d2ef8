// `cmap replay`: one robot of a CMAP recording published as ROS 2 topics
// (peers/ros2/replay.h; docs/ROS2.md), as the robot's drivers would: rt/<robot>/points,
// rt/<robot>/odom and rt/tf_static, with the recorded stamps. Progress and the summary go
// to stderr and stdout; exit 0 at the end or on SIGINT/SIGTERM, 1 for a bad dataset or a
// DDS failure, 2 for a malformed command line.
#include <fmt/format.h>

#include <atomic>
#include <csignal>
#include <iostream>
#include <memory>

#include "cmap/commands.h"
#include "io/dataset.h"
#include "peers/ros2/replay.h"

namespace cmap::cli {
namespace {

struct ReplayArgs {
  std::string data;
  peers::ros2::ReplayOptions options;
};

// Set by SIGINT/SIGTERM so the replay stops between messages and its participant leaves
// the domain cleanly; a signal handler can reach nothing else.
std::atomic<bool> g_stop{false};

void OnSignal(int) { g_stop = true; }

void InstallSignalHandlers() {
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int RunReplay(const ReplayArgs& args) {
  const StatusOr<Dataset> dataset = ReadDataset(args.data);
  if (!dataset.ok()) {
    std::cerr << "cmap replay: " << dataset.status().message() << "\n";
    return 1;
  }
  InstallSignalHandlers();
  const peers::ros2::ReplayOptions& o = args.options;
  std::cerr << fmt::format("cmap replay: {} of {} on DDS domain {} at {}\n", o.robot, args.data,
                           o.dds.domain_id,
                           o.rate > 0 ? fmt::format("{}x real time", o.rate) : "full speed");
  const auto summary = peers::ros2::Replay(*dataset, o, &g_stop);
  if (!summary.ok()) {
    std::cerr << "cmap replay: " << summary.status().message() << "\n";
    return 1;
  }
  std::cout << fmt::format(
      "{} {}: {} clouds ({} non-finite points left out), {} odometry samples, {} detections in "
      "{:.2f} s{}\n",
      summary->stopped ? "stopped replaying" : "replayed", o.robot, summary->clouds,
      summary->non_finite_points, summary->odometry, summary->detections, summary->wall_s,
      o.wait_for_subscribers_s > 0 && !summary->subscribers_matched
          ? " (no subscriber had matched when it started)"
          : "");
  return 0;
}

}  // namespace

void RegisterReplayCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ReplayArgs>();
  peers::ros2::ReplayOptions& o = args->options;
  CLI::App* cmd = app.add_subcommand("replay",
                                     "Publish one robot of a recording as ROS 2 topics "
                                     "(rt/<robot>/points, rt/<robot>/odom, rt/tf_static)");
  cmd->add_option("--data", args->data, "The dataset folder (docs/DATASET.md)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--robot", o.robot, "The robot to publish, by name")->required();
  cmd->add_option("--rate", o.rate, "Recording seconds per wall second; 0: as fast as possible")
      ->capture_default_str();
  cmd->add_option("--domain", o.dds.domain_id, "DDS domain id (ROS_DOMAIN_ID)")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  cmd->add_flag("--loopback", o.dds.loopback_only, "UDPv4 on 127.0.0.1 only (one host, tests)");
  cmd->add_option("--wait-for-subscribers", o.wait_for_subscribers_s,
                  "Seconds to wait for a reader of the points and odometry before starting")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->callback([args, &exit_code] { exit_code = RunReplay(*args); });
}

}  // namespace cmap::cli

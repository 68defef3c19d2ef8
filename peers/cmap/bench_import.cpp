// `cmap bench import`: how long one robot of a recording takes to import from a ROS 1
// bag (issue 14: a 300 s, 3000-scan robot in under 30 s on one core). The robot is
// written as a bag first (io/rosbag_write.h), then imported (io/rosbag_import.h) into
// a fresh dataset, on this thread; the write is timed apart and not counted.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "cmap/commands.h"
#include "cmap/paths.h"
#include "common/clock.h"
#include "io/dataset.h"
#include "io/rosbag_import.h"
#include "io/rosbag_write.h"

namespace cmap::cli {
namespace {

struct BenchImportArgs {
  std::string data;
  std::string robot = "reu1";
  std::string work = "out/bench/import";
};

int RunBenchImport(const BenchImportArgs& args) {
  auto dataset = ReadDataset(args.data);
  if (!dataset.ok()) {
    std::cerr << "cmap bench import: " << dataset.status().message() << "\n";
    return 1;
  }
  const RobotDataset* robot = nullptr;
  for (const RobotDataset& r : dataset->robots) robot = r.name == args.robot ? &r : robot;
  if (robot == nullptr) {
    std::cerr << "cmap bench import: " << args.data << " has no robot '" << args.robot << "'\n";
    return 1;
  }
  namespace fs = std::filesystem;
  // Emptied only when an earlier run of this bench left its marker there.
  auto work = PrepareOutputDir(args.work, ".cmap-bench-import");
  if (!work.ok()) {
    std::cerr << "cmap bench import: " << work.status().message() << "\n";
    return 1;
  }
  std::error_code ec;
  const std::string bag = (fs::path(work->path) / (robot->name + ".bag")).string();
  const double write0 = SteadySeconds();
  if (Status st = WriteRobotRosbag(*robot, bag, 1.7e9); !st.ok()) {
    std::cerr << "cmap bench import: " << st.message() << "\n";
    return 1;
  }
  const double write_s = SteadySeconds() - write0;
  RosbagImportOptions options;
  options.robot_name = robot->name;
  options.points_topic = "/points";
  options.odometry_topic = "/odom";
  const double wall0 = SteadySeconds(), cpu0 = ThreadCpuSeconds();
  auto summary = ImportRosbag(bag, (fs::path(work->path) / "dataset").string(), options);
  const double wall_s = SteadySeconds() - wall0, cpu_s = ThreadCpuSeconds() - cpu0;
  if (!summary.ok()) {
    std::cerr << "cmap bench import: " << summary.status().message() << "\n";
    return 1;
  }
  std::cout << fmt::format(
      "bench import: robot {} of {}: {} scans ({} points) over {:.0f} s, bag {:.0f} MB written in {:.1f} s; "
      "import {:.2f} s wall, {:.2f} s CPU on one thread\n",
      robot->name, args.data, summary->num_scans, summary->points_written,
      robot->scan_stamps.back() - robot->scan_stamps.front(), double(fs::file_size(bag, ec)) / 1e6, write_s,
      wall_s, cpu_s);
  fs::remove(bag, ec);  // gigabytes for a long robot
  return 0;
}

}  // namespace

void RegisterBenchImportCommand(CLI::App& bench, int& exit_code) {
  auto args = std::make_shared<BenchImportArgs>();
  CLI::App* cmd = bench.add_subcommand("import", "A recording's robot written as a ROS 1 bag, then imported: the import timed");
  cmd->add_option("--data", args->data, "the recording (cmap sim's output)")->required();
  cmd->add_option("--robot", args->robot, "its robot to import")->capture_default_str();
  cmd->add_option("--work", args->work, "scratch folder: new, empty, or this bench's from an earlier run")
      ->capture_default_str();
  cmd->callback([args, &exit_code] { exit_code = RunBenchImport(*args); });
}

}  // namespace cmap::cli

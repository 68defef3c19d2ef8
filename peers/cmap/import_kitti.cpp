// `cmap import kitti`: a KITTI odometry sequence folder appended as one robot to a CMAP
// dataset (importers/kitti_import.h; docs/DATASET.md, "KITTI odometry folders").
#include <fmt/format.h>
#include <unistd.h>

#include <iostream>
#include <memory>
#include <optional>

#include "cmap/commands.h"
#include "importers/kitti_import.h"

namespace cmap::cli {
namespace {

struct ImportKittiArgs {
  std::string sequence_dir;
  std::string out;
  importers::KittiImportOptions options;
};

// One line redrawn in place on a terminal; a line per 10 % otherwise (logs, CI).
void PrintProgress(int done, int total) {
  static int last_decile = -1;
  const double fraction = total > 0 ? double(done) / total : 1.0;
  if (isatty(STDERR_FILENO)) {
    std::cerr << fmt::format("\r  scans {:5d}/{:5d} [{:<30}]", done, total, std::string(size_t(30 * fraction), '#'))
              << std::flush;
    if (done == total) std::cerr << "\n";
  } else if (int(10 * fraction) != last_decile) {
    last_decile = int(10 * fraction);
    std::cerr << fmt::format("  scans {}/{} ({:.0f} %)\n", done, total, 100 * fraction);
  }
}

int RunImportKitti(ImportKittiArgs& args) {
  args.options.progress = PrintProgress;
  std::cerr << fmt::format("cmap import kitti: {} -> {} as robot '{}'\n", args.sequence_dir, args.out,
                           args.options.robot_name);
  auto summary = importers::ImportKittiSequence(args.sequence_dir, args.out, args.options);
  if (!summary.ok()) {
    std::cerr << "cmap import kitti: " << summary.status().message() << "\n";
    return 1;
  }
  std::cout << fmt::format("{} {}: robot '{}' (id {}), {} scans, stamps {:.3f} to {:.3f} s, {}, {}\n",
                           summary->created_dataset ? "created" : "appended to", args.out,
                           args.options.robot_name, summary->robot_id, summary->scans, summary->first_stamp_s,
                           summary->last_stamp_s, summary->has_groundtruth ? "ground truth" : "no ground truth",
                           summary->synthetic_odometry
                               ? fmt::format("synthetic odometry (seed {})", args.options.odometry_seed)
                               : "odometry from " + args.options.odometry_tum);
  return 0;
}

}  // namespace

void RegisterImportKittiCommand(CLI::App& import, int& exit_code) {
  auto args = std::make_shared<ImportKittiArgs>();
  CLI::App* cmd = import.add_subcommand(
      "kitti", "Append a KITTI odometry sequence (velodyne/, times.txt, calib.txt, poses.txt) as one robot");
  cmd->add_option("SEQ_DIR", args->sequence_dir, "the sequence folder, e.g. dataset/sequences/00")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--robot", args->options.robot_name, "the robot's name (and folder) in the dataset")->required();
  cmd->add_option("--out", args->out, "the dataset folder, created when it has no dataset.yaml")->required();
  cmd->add_option("--id", args->options.robot_id, "robot id (default: one above the dataset's highest)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--from", args->options.from_scan, "first scan imported (inclusive, default 0)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--to", args->options.to_scan, "scan the slice stops before (exclusive, default: the end)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--odometry-seed", args->options.odometry_seed,
                  "seed of the synthetic odometry drawn from poses.txt (default 0)");
  cmd->add_option("--odometry-tum", args->options.odometry_tum,
                  "T_odom_body TUM file to use as odometry instead of the synthetic one")
      ->check(CLI::ExistingFile);
  cmd->callback([args, &exit_code] { exit_code = RunImportKitti(*args); });
}

}  // namespace cmap::cli

// `cmap eval --gt GT.tum --est EST.tum`: trajectory accuracy against ground
// truth (ATE, rotation, per-axis errors, drift, RPE), printed as a table or one
// JSON object, with an optional error-against-distance CSV and SVG plots
// (drawn by gnuplot, evaluation/plots.h).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <utility>
#include <nlohmann/json.hpp>

#include "cmap/commands.h"
#include "evaluation/plots.h"
#include "evaluation/trajectory_metrics.h"
#include "io/trajectory_io.h"

namespace cmap::cli {
namespace {

struct EvalArgs {
  std::string gt_path;
  std::string est_path;
  std::string est2_path;  // optional second estimate (odometry) for comparison
  std::string align = "none";
  double max_time_diff_s = EvaluationOptions{}.max_time_diff_s;
  std::vector<double> rpe_lengths_m = EvaluationOptions{}.rpe_segment_lengths_m;
  std::string csv_path;
  std::string svg_dir;
  double drift_line_percent = 2.0;
  bool json = false;
};

// One evaluated estimate and the trajectory it came from.
struct Run {
  std::string label;
  Trajectory trajectory;
  TrajectoryErrors errors;
};

std::string Label(const std::string& path) { return std::filesystem::path(path).stem().string(); }

StatusOr<Run> LoadAndEvaluate(const std::string& path, const Trajectory& gt,
                              const std::string& gt_path, const EvaluationOptions& options) {
  StatusOr<Trajectory> est = ReadTum(path);
  if (!est.ok()) return est.status();
  StatusOr<TrajectoryErrors> errors = EvaluateTrajectory(gt, *est, options);
  if (!errors.ok()) {
    return Status(errors.status().code(),
                  fmt::format("{} against {}: {}", path, gt_path, errors.status().message()));
  }
  return Run{Label(path), std::move(est).value(), std::move(errors).value()};
}

Status WritePlots(const std::string& dir, const Trajectory& gt, const std::vector<Run>& runs,
                  double drift_line_percent) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) return IoError(fmt::format("cannot create '{}': {}", dir, ec.message()));
  LinePlot error_plot{"Translation error against distance travelled", "distance travelled [m]",
                      "translation error [m]", {}, false, 720, 480};
  LinePlot path_plot{"Path (x-y)", "x [m]", "y [m]", {PathSeries(gt, "ground truth")}, true, 720,
                     720};
  double max_distance_m = 0.0;
  for (const Run& run : runs) {
    error_plot.series.push_back(ErrorSeries(run.errors, run.label));
    path_plot.series.push_back(PathSeries(
        TransformTrajectory(run.errors.T_gtworld_estworld, run.trajectory), run.label));
    max_distance_m = std::max(max_distance_m, run.errors.distance_m);
  }
  error_plot.series.push_back(DriftLine(max_distance_m, drift_line_percent));
  const std::filesystem::path base(dir);
  for (const auto& [name, plot] : {std::pair{"error_vs_distance.svg", &error_plot},
                                   std::pair{"path_xy.svg", &path_plot}}) {
    StatusOr<std::string> svg = RenderSvg(*plot);
    if (!svg.ok()) return svg.status();
    CMAP_RETURN_IF_ERROR(WriteFileAtomically((base / name).string(), *svg));
  }
  return Status::Ok();
}

nlohmann::json Array3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json ToJson(const TrajectoryErrors& e) {
  nlohmann::json rpe = nlohmann::json::array();
  for (const SegmentError& s : e.rpe) {
    rpe.push_back({{"length_m", s.length_m},
                   {"pairs", s.pairs},
                   {"trans_rmse_m", s.translation_rmse_m},
                   {"trans_mean_percent", s.translation_mean_percent},
                   {"rot_rmse_deg", s.rotation_rmse_deg}});
  }
  // NaN (no drift on a stationary path, RPE segments without pairs) dumps as null.
  return {{"ate_rmse_m", e.ate_rmse_m},       {"rot_rmse_deg", e.rot_rmse_deg},
          {"mae_xyz_m", Array3(e.mae_xyz_m)}, {"mse_xyz_m2", Array3(e.mse_xyz_m2)},
          {"mae_rpy_deg", Array3(e.mae_rpy_deg)}, {"mse_rpy_deg2", Array3(e.mse_rpy_deg2)},
          {"distance_m", e.distance_m},       {"drift_percent", e.drift_percent},
          {"final_error_m", e.final_error_m}, {"matched_poses", e.poses.size()},
          {"alignment", AlignmentModeName(e.alignment)}, {"rpe", rpe}};
}

std::string Xyz(const Eigen::Vector3d& v, int precision) {
  return fmt::format("{:.{}f} {:.{}f} {:.{}f}", v.x(), precision, v.y(), precision, v.z(),
                     precision);
}

void PrintRpe(const std::vector<SegmentError>& rpe) {
  for (const SegmentError& s : rpe) {
    const std::string name = fmt::format("RPE {:g} m", s.length_m);
    if (s.pairs == 0) {
      fmt::print("{:<24} no segment this long\n", name);
      continue;
    }
    fmt::print("{:<24} {} pairs, trans RMSE {:.4f} m ({:.3f} %), rot RMSE {:.4f} deg\n", name,
               s.pairs, s.translation_rmse_m, s.translation_mean_percent, s.rotation_rmse_deg);
  }
}

void PrintTable(const Run& run) {
  const TrajectoryErrors& e = run.errors;
  fmt::print("{:<24} {}\n", "estimate", run.label);
  fmt::print("{:<24} {}\n", "alignment", AlignmentModeName(e.alignment));
  fmt::print("{:<24} {}\n", "matched poses", e.poses.size());
  fmt::print("{:<24} {:.4f}\n", "ATE RMSE [m]", e.ate_rmse_m);
  fmt::print("{:<24} {:.4f}\n", "rotation RMSE [deg]", e.rot_rmse_deg);
  fmt::print("{:<24} {}\n", "MAE x y z [m]", Xyz(e.mae_xyz_m, 4));
  fmt::print("{:<24} {}\n", "MSE x y z [m^2]", Xyz(e.mse_xyz_m2, 4));
  fmt::print("{:<24} {}\n", "MAE roll pitch yaw [deg]", Xyz(e.mae_rpy_deg, 4));
  fmt::print("{:<24} {:.3f}\n", "distance [m]", e.distance_m);
  fmt::print("{:<24} {:.4f}\n", "final error [m]", e.final_error_m);
  if (std::isnan(e.drift_percent)) {
    fmt::print("{:<24} {}\n", "drift [% of distance]", "n/a (ground truth does not move)");
  } else {
    fmt::print("{:<24} {:.3f}\n", "drift [% of distance]", e.drift_percent);
  }
  PrintRpe(e.rpe);
}

StatusOr<EvaluationOptions> MakeOptions(const EvalArgs& args) {
  StatusOr<AlignmentMode> mode = ParseAlignmentMode(args.align);
  if (!mode.ok()) return mode.status();
  EvaluationOptions options;
  options.alignment = *mode;
  options.max_time_diff_s = args.max_time_diff_s;
  options.rpe_segment_lengths_m = args.rpe_lengths_m;
  CMAP_RETURN_IF_ERROR(options.Validate());
  return options;
}

Status WriteOutputs(const EvalArgs& args, const Trajectory& gt, const std::vector<Run>& runs) {
  if (!args.csv_path.empty()) {
    CMAP_RETURN_IF_ERROR(WriteFileAtomically(args.csv_path, ErrorsToCsv(runs.front().errors)));
  }
  if (!args.svg_dir.empty()) {
    CMAP_RETURN_IF_ERROR(WritePlots(args.svg_dir, gt, runs, args.drift_line_percent));
  }
  return Status::Ok();
}

int Fail(const Status& status, int exit_code) {
  std::cerr << "cmap eval: " << status.message() << "\n";
  return exit_code;
}

int RunEval(const EvalArgs& args) {
  const StatusOr<EvaluationOptions> options = MakeOptions(args);
  if (!options.ok()) return Fail(options.status(), 2);
  const StatusOr<Trajectory> gt = ReadTum(args.gt_path);
  if (!gt.ok()) return Fail(gt.status(), 1);
  std::vector<Run> runs;
  for (const std::string& path : {args.est_path, args.est2_path}) {
    if (path.empty()) continue;
    StatusOr<Run> run = LoadAndEvaluate(path, *gt, args.gt_path, *options);
    if (!run.ok()) return Fail(run.status(), 1);
    runs.push_back(std::move(run).value());
  }
  if (Status s = WriteOutputs(args, *gt, runs); !s.ok()) return Fail(s, 1);
  if (args.json) {
    nlohmann::json j = ToJson(runs.front().errors);
    if (runs.size() > 1) j["est2"] = ToJson(runs[1].errors);
    std::cout << j.dump() << "\n";
    return 0;
  }
  for (const Run& run : runs) PrintTable(run);
  return 0;
}

}  // namespace

void RegisterEvalCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand("eval", "Trajectory accuracy against ground truth (TUM)");
  cmd->add_option("--gt", args->gt_path, "ground-truth trajectory (TUM)")->required();
  cmd->add_option("--est", args->est_path, "estimated trajectory (TUM)")->required();
  cmd->add_option("--est2", args->est2_path,
                  "second estimate (e.g. odometry), evaluated and plotted beside the first");
  cmd->add_option("--align", args->align, "none | se3 (Umeyama, no scale)")
      ->check(CLI::IsMember({"none", "se3"}));
  cmd->add_option("--max-time-diff", args->max_time_diff_s,
                  "association tolerance between stamps [s]")
      ->capture_default_str();
  cmd->add_option("--rpe-lengths", args->rpe_lengths_m, "RPE segment lengths [m], e.g. 1,10,100")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--csv", args->csv_path, "write error against distance travelled (CSV)");
  cmd->add_option("--svg-dir", args->svg_dir,
                  "write error_vs_distance.svg and path_xy.svg into this folder");
  cmd->add_option("--drift-line", args->drift_line_percent,
                  "drift reference line in the error plot [% of distance]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--json", args->json, "print one JSON object");
  cmd->callback([args, &exit_code] { exit_code = RunEval(*args); });
}

}  // namespace cmap::cli

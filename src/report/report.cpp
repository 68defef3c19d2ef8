#include "report/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "io/dataset.h"
#include "io/trajectory_io.h"
#include "report/cloud_sample.h"
#include "report/elevation_panels.h"
#include "report/figures.h"
#include "report/html.h"
#include "report/robot_results.h"
#include "report/run_summary.h"
#include "report/scene.h"

namespace cmap::report {
namespace {

namespace fs = std::filesystem;

// The folder holding the team map's files, or empty.
std::string FindMapDir(const fs::path& run_dir, const RunSummary& summary) {
  if (fs::exists(run_dir / "map" / "cloud.ply") || fs::exists(run_dir / "map" / "elevation.tif")) {
    return (run_dir / "map").string();
  }
  for (const RobotRunSummary& r : summary.robots) {
    const fs::path dir = run_dir / r.name / "map";
    if (fs::exists(dir / "cloud.ply") || fs::exists(dir / "elevation.tif")) return dir.string();
  }
  return "";
}

StatusOr<std::vector<Trajectory>> ReadEstimates(const fs::path& run_dir, const RunSummary& summary) {
  std::vector<Trajectory> estimates;
  for (const RobotRunSummary& r : summary.robots) {
    auto estimate = ReadTum((run_dir / r.estimate_tum).string());
    if (!estimate.ok()) return estimate.status();
    estimates.push_back(std::move(*estimate));
  }
  return estimates;
}

// Copies three.js and its orbit controls into report/three/.
Status CopyThreeJs(const std::string& three_js_dir, const fs::path& report_dir) {
  const fs::path source(three_js_dir);
  const std::pair<fs::path, const char*> files[] = {
      {source / "three.min.js", "three.min.js"},
      {source / "examples" / "js" / "controls" / "OrbitControls.js", "OrbitControls.js"}};
  std::error_code ec;
  fs::create_directories(report_dir / "three", ec);
  for (const auto& [from, name] : files) {
    if (!fs::exists(from)) {
      return FailedPrecondition(fmt::format("{} is missing (scripts/deps.sh installs libjs-three)", from.string()));
    }
    fs::copy_file(from, report_dir / "three" / name, fs::copy_options::overwrite_existing, ec);
    if (ec) return IoError(fmt::format("cannot copy {}: {}", from.string(), ec.message()));
  }
  return Status::Ok();
}

// The 3-D view's cloud, or nullopt with a note.
std::optional<CloudSample> LoadCloud(const std::string& map_dir, std::size_t max_points,
                                     std::vector<std::string>* notes) {
  const fs::path ply = fs::path(map_dir) / "cloud.ply";
  if (map_dir.empty() || !fs::exists(ply)) {
    notes->push_back("no map/cloud.ply in this run: the 3-D view shows the trajectories only");
    return std::nullopt;
  }
  auto cloud = ReadCloudSample(ply.string(), max_points);
  if (!cloud.ok()) {
    notes->push_back("the cloud is unreadable: " + cloud.status().message());
    return std::nullopt;
  }
  return std::move(*cloud);
}

std::string CloudCaption(const std::optional<CloudSample>& cloud, const std::string& map_dir) {
  if (!cloud) return "No global cloud in this run (absent): trajectories only.";
  return fmt::format("The global cloud from {}/cloud.ply: {} of its {} points (every {}-th), with every "
                     "robot's trajectories.",
                     map_dir, cloud->xyz_in_world.cols(), cloud->total_points,
                     cloud->xyz_in_world.cols() ? (cloud->total_points + cloud->xyz_in_world.cols() - 1) /
                                                      static_cast<std::size_t>(cloud->xyz_in_world.cols())
                                                : 0);
}

}  // namespace

Status ReportOptions::Validate() const {
  if (max_cloud_points == 0) return InvalidArgument("max_cloud_points must be at least 1");
  if (max_path_points < 2) return InvalidArgument("max_path_points must be at least 2");
  if (max_elevation_side_cells < 1) return InvalidArgument("max_elevation_side_cells must be at least 1");
  if (!(std::isfinite(drift_line_percent) && drift_line_percent >= 0.0)) {
    return InvalidArgument("drift_line_percent must be finite and non-negative");
  }
  return Status::Ok();
}

// 1. the run and its recording, 2. per-robot figures against ground truth,
// 3. the map's figures and 3-D cloud when the run has them, 4. the page.
StatusOr<ReportResult> WriteReport(const std::string& run_dir, const ReportOptions& options) {
  CMAP_RETURN_IF_ERROR(options.Validate());
  const fs::path run(run_dir);
  auto summary = ReadRunSummary((run / "summary.json").string());
  if (!summary.ok()) return summary.status();
  const std::string data_dir = options.data_dir.empty() ? summary->dataset : options.data_dir;
  if (data_dir.empty()) return FailedPrecondition("the run names no recording: pass its folder with --data");
  auto dataset = ReadDataset(data_dir);
  if (!dataset.ok()) return dataset.status();
  auto estimates = ReadEstimates(run, *summary);
  if (!estimates.ok()) return estimates.status();
  auto robots = EvaluateRobots(*dataset, summary->robots, *estimates);
  if (!robots.ok()) return robots.status();
  auto trajectory_figures = TrajectoryFigures(*robots, options.drift_line_percent, options.plots);
  if (!trajectory_figures.ok()) return trajectory_figures.status();

  const std::string map_dir = FindMapDir(run, *summary);
  const std::string truth = dataset->groundtruth_elevation.empty()
                                ? ""
                                : (fs::path(data_dir) / dataset->groundtruth_elevation).string();
  ElevationPanels elevation = LoadElevationPanels(map_dir, truth, options.max_elevation_side_cells);
  auto elevation_figures = ElevationFigures(elevation, options.plots);
  if (!elevation_figures.ok()) return elevation_figures.status();
  if (std::none_of(robots->begin(), robots->end(), [](const RobotResult& r) { return r.scored; })) {
    elevation.notes.insert(elevation.notes.begin(),
                           "Nothing could be scored: the recording has no ground truth. The paths are the "
                           "optimised estimate in the team's frame.");
  }
  ReportResult result;
  result.notes = elevation.notes;
  const std::optional<CloudSample> cloud = LoadCloud(map_dir, options.max_cloud_points, &result.notes);

  const fs::path report_dir = run / "report";
  CMAP_RETURN_IF_ERROR(CopyThreeJs(options.three_js_dir, report_dir));
  Page page{run_dir, summary->command, data_dir, std::move(*robots), std::move(*trajectory_figures),
            std::move(*elevation_figures), elevation.notes, CloudCaption(cloud, map_dir), ""};
  page.scene_script = SceneScript(page.robots, cloud, options.max_path_points);
  result.index_html = (report_dir / "index.html").string();
  CMAP_RETURN_IF_ERROR(WriteFileAtomically(result.index_html, RenderPage(page)));
  for (const auto* figures : {&page.trajectory_figures, &page.elevation_figures}) {
    for (const Figure& f : *figures) result.figure_ids.push_back("fig-" + f.id);
  }
  result.cloud_points_total = cloud ? cloud->total_points : 0;
  result.cloud_points_shown = cloud ? static_cast<std::size_t>(cloud->xyz_in_world.cols()) : 0;
  return result;
}

}  // namespace cmap::report

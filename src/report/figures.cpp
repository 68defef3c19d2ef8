#include "report/figures.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <iterator>

#include "map/map_io.h"

namespace cmap::report {
namespace {

constexpr const char* kGroundTruthColour = "#000000";
constexpr const char* kOdometryColour = "#ff7f0e";
constexpr const char* kEstimateColour = "#1f77b4";

StatusOr<Figure> Draw(const std::string& id, const std::string& caption, const LinePlot& plot,
                      const PlotOptions& options) {
  auto svg = RenderSvg(plot, options);
  if (!svg.ok()) return svg.status();
  return Figure{id, caption, std::move(*svg)};
}

StatusOr<Figure> PathFigure(const RobotResult& r, const PlotOptions& options) {
  LinePlot plot{r.run.name + ": path (x-y)", "x [m]", "y [m]", {}, true, 560, 520};
  if (!r.scored) {
    plot.series.push_back(PathSeries(r.estimate_in_world, "optimised"));
    plot.series.back().colour = kEstimateColour;
    return Draw("paths-" + HtmlId(r.run.name),
                fmt::format("{}: the optimised estimate in the team's frame (no ground truth to compare with).",
                            r.run.name),
                plot, options);
  }
  plot.series.push_back(PathSeries(r.groundtruth, "ground truth"));
  plot.series.back().colour = kGroundTruthColour;
  plot.series.push_back(PathSeries(r.odometry_in_world, "odometry"));
  plot.series.back().colour = kOdometryColour;
  plot.series.back().dashed = true;
  plot.series.push_back(PathSeries(r.estimate_in_world, "optimised"));
  plot.series.back().colour = kEstimateColour;
  const std::string how = r.own_alignment ? "aligned on its own (no separator to the team)"
                                          : "aligned with the team's one transform";
  return Draw("paths-" + HtmlId(r.run.name),
              fmt::format("{}: ground truth, dead reckoning from the true start, and the optimised "
                          "estimate {}.", r.run.name, how),
              plot, options);
}

StatusOr<Figure> ErrorFigure(const std::vector<RobotResult>& robots, double percent,
                             const PlotOptions& options) {
  LinePlot plot{"Translation error against distance travelled", "distance travelled [m]",
                "error norm [m]", {}, false, 760, 460};
  double max_distance_m = 0.0;
  for (const RobotResult& r : robots) {
    plot.series.push_back(ErrorSeries(r.odometry_errors, r.run.name + " odometry"));
    plot.series.back().colour = RobotHexColour(r.run.robot);
    plot.series.back().dashed = true;
    plot.series.push_back(ErrorSeries(r.estimate_errors, r.run.name + " optimised"));
    plot.series.back().colour = RobotHexColour(r.run.robot);
    max_distance_m = std::max({max_distance_m, r.estimate_errors.distance_m, r.odometry_errors.distance_m});
  }
  plot.series.push_back(DriftLine(max_distance_m, percent));
  return Draw("error-distance",
              fmt::format("Error norm of each robot's odometry (dashed) and optimised estimate "
                          "against the distance it travelled; the grey line is {:g} % of it.",
                          percent),
              plot, options);
}

// One bar pair (odometry, optimised) per robot and axis.
StatusOr<Figure> MaeFigure(const std::vector<RobotResult>& robots, bool rotation,
                           const PlotOptions& options) {
  const char* axes[3] = {"x", "y", "z"};
  const char* angles[3] = {"roll", "pitch", "yaw"};
  BarChart chart{rotation ? "MAE per rotation axis" : "MAE per axis",
                 rotation ? "MAE [deg]" : "MAE [m]", {}, {"odometry", "optimised"}, {{}, {}},
                 760, 420};
  for (const RobotResult& r : robots) {
    const Eigen::Vector3d before = rotation ? r.odometry_errors.mae_rpy_deg : r.odometry_errors.mae_xyz_m;
    const Eigen::Vector3d after = rotation ? r.estimate_errors.mae_rpy_deg : r.estimate_errors.mae_xyz_m;
    for (int a = 0; a < 3; ++a) {
      chart.categories.push_back(r.run.name + " " + (rotation ? angles[a] : axes[a]));
      chart.values[0].push_back(before[a]);
      chart.values[1].push_back(after[a]);
    }
  }
  auto svg = RenderSvg(chart, options);
  if (!svg.ok()) return svg.status();
  return Figure{rotation ? "mae-rotation" : "mae-position",
                rotation ? "Mean absolute roll, pitch and yaw error before (odometry) and after "
                           "optimisation."
                         : "Mean absolute position error per world axis before (odometry) and "
                           "after optimisation.",
                std::move(*svg)};
}

}  // namespace

std::string RobotHexColour(RobotId robot) {
  const map::Rgb c = map::RobotColour(robot);
  return fmt::format("#{:02x}{:02x}{:02x}", c[0], c[1], c[2]);
}

std::string HtmlId(const std::string& name) {
  std::string id;
  for (unsigned char c : name) id += std::isalnum(c) ? static_cast<char>(std::tolower(c)) : '-';
  return id;
}

StatusOr<std::vector<Figure>> TrajectoryFigures(const std::vector<RobotResult>& robots,
                                                double drift_line_percent,
                                                const PlotOptions& options) {
  std::vector<Figure> figures;
  for (const RobotResult& r : robots) {
    auto f = PathFigure(r, options);
    if (!f.ok()) return f.status();
    figures.push_back(std::move(*f));
  }
  std::vector<RobotResult> scored;
  std::copy_if(robots.begin(), robots.end(), std::back_inserter(scored), [](const RobotResult& r) { return r.scored; });
  if (scored.empty()) return figures;  // nothing to draw errors of
  for (auto f : {ErrorFigure(scored, drift_line_percent, options), MaeFigure(scored, false, options),
                 MaeFigure(scored, true, options)}) {
    if (!f.ok()) return f.status();
    figures.push_back(std::move(*f));
  }
  return figures;
}

StatusOr<std::vector<Figure>> ElevationFigures(const ElevationPanels& panels,
                                               const PlotOptions& options) {
  std::vector<Figure> figures;
  for (const ElevationLayer& layer : panels.layers) {
    const std::string id = HtmlId(layer.label);
    ImagePlot height{"Elevation at the " + layer.label, "height [m]", layer.grid.cell_size_m,
                     layer.grid.x_min_m, layer.grid.y_min_m, layer.grid.height_m,
                     ImagePlot::Palette::kHeight, std::nullopt, 560, 480};
    auto svg = RenderSvg(height, options);
    if (!svg.ok()) return svg.status();
    figures.push_back({"elevation-" + id,
                       fmt::format("The elevation map built at the {} ({:.2f} m cells as shown).",
                                   layer.label, layer.grid.cell_size_m),
                       std::move(*svg)});
    if (!layer.error_m) continue;
    ImagePlot error{"Elevation error at the " + layer.label, "map - ground truth [m]",
                    layer.grid.cell_size_m, layer.grid.x_min_m, layer.grid.y_min_m, *layer.error_m,
                    ImagePlot::Palette::kSignedError, std::nullopt, 560, 480};
    auto error_svg = RenderSvg(error, options);
    if (!error_svg.ok()) return error_svg.status();
    figures.push_back({"elevation-error-" + id,
                       fmt::format("Height minus the ground-truth terrain at the {}: RMSE {:.3f} m "
                                   "over {} cells as shown.",
                                   layer.label, layer.error_rmse_m, layer.error_cells),
                       std::move(*error_svg)});
  }
  return figures;
}

}  // namespace cmap::report

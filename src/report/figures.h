// The report's plots, drawn by gnuplot through evaluation/plots.h:
//   paths-<robot>     x-y paths of ground truth, odometry and the estimate
//   error-distance    error norm against distance, every robot, and the drift line
//   mae-position      MAE per axis (x y z) before (odometry) and after
//   mae-rotation      MAE of roll, pitch, yaw before and after
//   elevation-<n>     each elevation layer, and elevation-error-<n> its error
// Figure ids are unique and safe as HTML ids ([a-z0-9-]).
// Fails with the first plot's failure (gnuplot missing or failing).
#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "evaluation/plots.h"
#include "report/elevation_panels.h"
#include "report/robot_results.h"

namespace cmap::report {

struct Figure {
  std::string id;
  std::string caption;  // one sentence under the plot
  std::string svg;      // the SVG document gnuplot wrote
};

StatusOr<std::vector<Figure>> TrajectoryFigures(const std::vector<RobotResult>& robots,
                                                double drift_line_percent,
                                                const PlotOptions& options);

StatusOr<std::vector<Figure>> ElevationFigures(const ElevationPanels& panels,
                                               const PlotOptions& options);

// The robot's colour in every figure and the 3-D view, "#rrggbb": the one
// map/map_io.h colours its points with in cloud.ply.
std::string RobotHexColour(RobotId robot);

// `name` lower-cased with every other character than [a-z0-9] made '-'.
std::string HtmlId(const std::string& name);

}  // namespace cmap::report

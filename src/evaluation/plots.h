// Evaluation plots drawn by gnuplot (Debian gnuplot-nox, its svg terminal):
// line plots (error against distance, x-y paths), grouped bar charts (MAE
// per axis before and after) and raster images (elevation and its error).
// This module only describes the plot and hands gnuplot data files and a
// script in a private temporary folder; gnuplot does all the drawing, so
// ticks, legends, colour boxes and clipping are a plotting tool's, not ours.
//
// Every Render* writes its inputs under options.work_dir (a fresh folder made
// with mkdtemp there, removed afterwards), runs `options.gnuplot_binary
// script.gp` as a child process with stdout and stderr captured, and returns
// the SVG document (UTF-8, one <svg> element; raster images are embedded as
// base64 PNG by gnuplot itself, so the document stands alone).
// Failures are values: kFailedPrecondition when gnuplot cannot be started (the message says scripts/deps.sh installs gnuplot-nox),
// kInternal when gnuplot exits non-zero or writes no SVG (with the tail of
// its stderr), kIoError when the temporary files cannot be written.
// Thread-safe: no shared state; each call has its own folder and process.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "evaluation/trajectory_metrics.h"
#include "io/trajectory_io.h"

namespace cmap {

// The plotting module's settings; defaults live here only.
struct PlotOptions {
  std::string gnuplot_binary = "gnuplot";  // looked up on PATH when it has no '/'
  std::string work_dir;                    // parent of the temporary folder; empty: the system's
  std::string font = "sans,11";            // gnuplot font spec
};

// One polyline in data units. Non-finite points are left out.
struct PlotSeries {
  std::string label;
  std::vector<Eigen::Vector2d> points;
  std::string colour;  // "#rrggbb"; empty picks one by index (Tableau 10)
  bool dashed = false;
};

struct LinePlot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<PlotSeries> series;  // series without finite points are not drawn nor listed
  // One metre is as long on x as on y; for maps, where a stretched axis would
  // hide heading errors.
  bool equal_axes = false;
  int width_px = 720;
  int height_px = 480;
};

// Groups of bars: values[s][c] is series s's bar in category c (e.g. series
// "odometry" and "optimised", categories "REU-1 x", "REU-1 y", ...).
// Non-finite values draw no bar.
struct BarChart {
  std::string title;
  std::string y_label;
  std::vector<std::string> categories;
  std::vector<std::string> series_labels;
  std::vector<std::vector<double>> values;  // [series][category]; short rows are padded with NaN
  int width_px = 720;
  int height_px = 420;
};

// A raster on a north-up grid: value(ix, iy) covers world x in
// [x_min_m + ix c, x_min_m + (ix + 1) c) and y likewise from y_min_m
// (ElevationGrid's convention); NaN cells are left blank.
struct ImagePlot {
  enum class Palette { kHeight, kSignedError };  // viridis; blue-white-red around 0
  std::string title;
  std::string colour_label;  // of the colour box, e.g. "height [m]"
  double cell_size_m = 1.0;
  double x_min_m = 0.0;
  double y_min_m = 0.0;
  Eigen::MatrixXf value;  // (ix, iy)
  Palette palette = Palette::kHeight;
  // Colour range; nullopt: the finite values' min and max (kSignedError:
  // symmetric around 0 at the largest magnitude).
  std::optional<std::pair<double, double>> range;
  int width_px = 560;
  int height_px = 480;
};

StatusOr<std::string> RenderSvg(const LinePlot& plot, const PlotOptions& options = {});
StatusOr<std::string> RenderSvg(const BarChart& chart, const PlotOptions& options = {});
StatusOr<std::string> RenderSvg(const ImagePlot& image, const PlotOptions& options = {});

// Translation error norm (m) against ground-truth distance travelled (m).
PlotSeries ErrorSeries(const TrajectoryErrors& errors, std::string label);
// The straight line error = percent / 100 * distance from 0 to max_distance_m,
// dashed: the drift budget the error curve is judged against.
PlotSeries DriftLine(double max_distance_m, double percent);
// The x-y positions (m) of `trajectory`, in its own world frame.
PlotSeries PathSeries(const Trajectory& trajectory, std::string label);

}  // namespace cmap

// Minimal SVG line plots for evaluation reports: error against distance
// travelled and planar (x-y) paths. Plain SVG 1.1 text, no plotting library;
// good enough to eyeball a run and to put in docs/, not publication styling.
// Pure functions, thread-safe.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "evaluation/trajectory_metrics.h"
#include "io/trajectory_io.h"

namespace cmap {

// One polyline in data units.
struct PlotSeries {
  std::string label;
  std::vector<Eigen::Vector2d> points;
  std::string colour;  // an SVG colour ("#d62728", "black"); empty picks one by index
  bool dashed = false;
};

struct LinePlot {
  std::string title;
  std::string x_label;
  std::string y_label;
  std::vector<PlotSeries> series;
  // One metre is as long on x as on y; for maps, where a stretched axis would
  // hide heading errors.
  bool equal_axes = false;
  int width_px = 720;
  int height_px = 480;
};

// The SVG document: a frame with ticks and labels, a legend, and one
// <polyline> per series that has points (empty series draw nothing). A plot
// with no points at all still renders its axes around [0, 1]. Labels are
// escaped for XML. Non-finite points are skipped.
std::string RenderSvg(const LinePlot& plot);

// Translation error norm (m) against ground-truth distance travelled (m).
PlotSeries ErrorSeries(const TrajectoryErrors& errors, std::string label);
// The straight line error = percent / 100 * distance from 0 to max_distance_m,
// dashed: the drift budget the error curve is judged against.
PlotSeries DriftLine(double max_distance_m, double percent);
// The x-y positions (m) of `trajectory`, in its own world frame.
PlotSeries PathSeries(const Trajectory& trajectory, std::string label);

}  // namespace cmap

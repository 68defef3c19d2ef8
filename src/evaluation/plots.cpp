#include "evaluation/plots.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <tuple>
#include <utility>

namespace cmap {
namespace {

constexpr double kMarginLeftPx = 70.0;
constexpr double kMarginRightPx = 20.0;
constexpr double kMarginTopPx = 40.0;
constexpr double kMarginBottomPx = 50.0;
constexpr std::array<const char*, 6> kPalette = {"#1f77b4", "#d62728", "#2ca02c",
                                                 "#9467bd", "#ff7f0e", "#7f7f7f"};

std::string EscapeXml(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// Data-to-pixel mapping of the plot area; y grows upwards in data, downwards
// in SVG.
struct Frame {
  Eigen::Vector2d min, max;  // data bounds shown
  double left_px, top_px, width_px, height_px;

  Eigen::Vector2d ToPixel(const Eigen::Vector2d& p) const {
    return {left_px + (p.x() - min.x()) / (max.x() - min.x()) * width_px,
            top_px + (max.y() - p.y()) / (max.y() - min.y()) * height_px};
  }
};

// Bounds of every finite point, padded by 5 %, never of zero width.
std::pair<Eigen::Vector2d, Eigen::Vector2d> DataBounds(const LinePlot& plot) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d hi = -lo;
  for (const auto& series : plot.series) {
    for (const auto& p : series.points) {
      if (!p.allFinite()) continue;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  if (!lo.allFinite()) return {Eigen::Vector2d::Zero(), Eigen::Vector2d::Ones()};
  for (int a = 0; a < 2; ++a) {
    const double pad = hi[a] > lo[a] ? 0.05 * (hi[a] - lo[a]) : 0.5;
    lo[a] -= pad;
    hi[a] += pad;
  }
  return {lo, hi};
}

Frame MakeFrame(const LinePlot& plot) {
  Frame f;
  std::tie(f.min, f.max) = DataBounds(plot);
  f.left_px = kMarginLeftPx;
  f.top_px = kMarginTopPx;
  f.width_px = plot.width_px - kMarginLeftPx - kMarginRightPx;
  f.height_px = plot.height_px - kMarginTopPx - kMarginBottomPx;
  if (plot.equal_axes) {
    // Widen the tighter axis until both have the same metres per pixel.
    const Eigen::Vector2d span = f.max - f.min;
    const double m_per_px = std::max(span.x() / f.width_px, span.y() / f.height_px);
    const Eigen::Vector2d half(0.5 * m_per_px * f.width_px, 0.5 * m_per_px * f.height_px);
    const Eigen::Vector2d centre = 0.5 * (f.min + f.max);
    f.min = centre - half;
    f.max = centre + half;
  }
  return f;
}

// Four to eight round tick values (1, 2 or 5 times a power of ten) in [lo, hi].
std::vector<double> Ticks(double lo, double hi) {
  const double raw = (hi - lo) / 8.0;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  const double m = raw / power;  // in [1, 10)
  const double step = power * (m <= 1.0 ? 1.0 : m <= 2.0 ? 2.0 : m <= 5.0 ? 5.0 : 10.0);
  std::vector<double> ticks;
  // Integer multiples of step, so rounding never accumulates into "0.30000004".
  for (double k = std::ceil(lo / step); k * step <= hi; k += 1.0) {
    ticks.push_back(k * step + 0.0);  // + 0.0 turns -0 into 0, which prints as "0"
  }
  return ticks;
}

std::string Axes(const LinePlot& plot, const Frame& f) {
  std::string out = fmt::format(
      "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"{:.1f}\" height=\"{:.1f}\" fill=\"none\" "
      "stroke=\"black\"/>\n",
      f.left_px, f.top_px, f.width_px, f.height_px);
  const double bottom = f.top_px + f.height_px;
  for (double t : Ticks(f.min.x(), f.max.x())) {
    const double x = f.ToPixel({t, f.min.y()}).x();
    out += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" "
                       "stroke=\"#dddddd\"/>\n<text x=\"{0:.1f}\" y=\"{3:.1f}\" "
                       "text-anchor=\"middle\">{4:g}</text>\n",
                       x, f.top_px, bottom, bottom + 16, t);
  }
  for (double t : Ticks(f.min.y(), f.max.y())) {
    const double y = f.ToPixel({f.min.x(), t}).y();
    out += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" "
                       "stroke=\"#dddddd\"/>\n<text x=\"{3:.1f}\" y=\"{4:.1f}\" "
                       "text-anchor=\"end\">{5:g}</text>\n",
                       f.left_px, y, f.left_px + f.width_px, f.left_px - 6, y + 4, t);
  }
  out += fmt::format("<text x=\"{:.1f}\" y=\"24\" text-anchor=\"middle\" font-size=\"16\">{}</text>\n",
                     f.left_px + f.width_px / 2, EscapeXml(plot.title));
  out += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n",
                     f.left_px + f.width_px / 2, bottom + 38, EscapeXml(plot.x_label));
  out += fmt::format("<text transform=\"translate(18 {:.1f}) rotate(-90)\" "
                     "text-anchor=\"middle\">{}</text>\n",
                     f.top_px + f.height_px / 2, EscapeXml(plot.y_label));
  return out;
}

std::string Stroke(const PlotSeries& series, std::size_t index) {
  const std::string colour =
      series.colour.empty() ? kPalette[index % kPalette.size()] : EscapeXml(series.colour);
  return fmt::format("stroke=\"{}\" stroke-width=\"1.5\"{}", colour,
                     series.dashed ? " stroke-dasharray=\"6,4\"" : "");
}

std::string Polyline(const PlotSeries& series, std::size_t index, const Frame& f) {
  std::string points;
  for (const auto& p : series.points) {
    if (!p.allFinite()) continue;
    const Eigen::Vector2d px = f.ToPixel(p);
    points += fmt::format("{}{:.2f},{:.2f}", points.empty() ? "" : " ", px.x(), px.y());
  }
  if (points.empty()) return "";
  return fmt::format("<polyline fill=\"none\" {} points=\"{}\"/>\n", Stroke(series, index),
                     points);
}

std::string Legend(const LinePlot& plot, const Frame& f) {
  std::string out;
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    const double y = f.top_px + 16 + 16 * static_cast<double>(i);
    const double x = f.left_px + 10;
    out += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" {}/>\n", x,
                       y, x + 24, y, Stroke(plot.series[i], i));
    out += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\">{}</text>\n", x + 30, y + 4,
                       EscapeXml(plot.series[i].label));
  }
  return out;
}

}  // namespace

std::string RenderSvg(const LinePlot& plot) {
  const Frame frame = MakeFrame(plot);
  std::string out = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" "
      "viewBox=\"0 0 {0} {1}\" font-family=\"sans-serif\" font-size=\"12\">\n"
      "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      plot.width_px, plot.height_px);
  out += Axes(plot, frame);
  for (std::size_t i = 0; i < plot.series.size(); ++i) out += Polyline(plot.series[i], i, frame);
  out += Legend(plot, frame);
  return out + "</svg>\n";
}

PlotSeries ErrorSeries(const TrajectoryErrors& errors, std::string label) {
  PlotSeries series{std::move(label), {}, "", false};
  for (const PoseError& p : errors.poses)
    series.points.emplace_back(p.distance_m, p.translation_error_m.norm());
  return series;
}

PlotSeries DriftLine(double max_distance_m, double percent) {
  return {fmt::format("{:g} % of distance", percent),
          {{0.0, 0.0}, {max_distance_m, percent / 100.0 * max_distance_m}},
          "#7f7f7f",
          true};
}

PlotSeries PathSeries(const Trajectory& trajectory, std::string label) {
  PlotSeries series{std::move(label), {}, "", false};
  for (const StampedPose& p : trajectory)
    series.points.emplace_back(p.T_world_body.translation.x(), p.T_world_body.translation.y());
  return series;
}

}  // namespace cmap

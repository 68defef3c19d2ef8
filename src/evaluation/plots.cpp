#include "evaluation/plots.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include "evaluation/gnuplot.h"

namespace cmap {
namespace {

using internal::GnuplotJob;
using internal::GnuplotQuote;

// Tableau 10, matplotlib's and the map files' default cycle.
constexpr std::array<const char*, 10> kPalette = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                                  "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
                                                  "#bcbd22", "#17becf"};

std::string Colour(const std::string& requested, std::size_t index) {
  return requested.empty() ? kPalette[index % kPalette.size()] : requested;
}

// The terminal, output and labels every plot starts with. noenhanced: labels
// are shown as written (robot names hold '_' and '-').
std::string Preamble(const GnuplotJob& job, const PlotOptions& options, int width_px,
                     int height_px, const std::string& title) {
  return fmt::format(
      "set terminal svg size {},{} font {} background '#ffffff' noenhanced\n"
      "set output {}\n"
      "set title {}\n"
      "set grid lc rgb '#dddddd'\n",
      width_px, height_px, GnuplotQuote(options.font), GnuplotQuote(job.Path("out.svg")),
      GnuplotQuote(title));
}

std::string Labels(const std::string& x_label, const std::string& y_label) {
  return fmt::format("set xlabel {}\nset ylabel {}\n", GnuplotQuote(x_label),
                     GnuplotQuote(y_label));
}

// "x y" rows of the finite points; empty when there are none.
std::string SeriesData(const PlotSeries& series) {
  std::string out;
  for (const Eigen::Vector2d& p : series.points) {
    if (p.allFinite()) out += fmt::format("{:.9g} {:.9g}\n", p.x(), p.y());
  }
  return out;
}

// The plot command's clauses, one per series with data (its file written).
StatusOr<std::vector<std::string>> LineClauses(const GnuplotJob& job, const LinePlot& plot) {
  std::vector<std::string> clauses;
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    const PlotSeries& s = plot.series[i];
    const std::string data = SeriesData(s);
    if (data.empty()) continue;
    const std::string name = fmt::format("series{}.dat", i);
    CMAP_RETURN_IF_ERROR(job.WriteFile(name, data));
    clauses.push_back(fmt::format("{} using 1:2 with lines lw 1.5 lc rgb {} dt {} title {}",
                                  GnuplotQuote(job.Path(name)), GnuplotQuote(Colour(s.colour, i)),
                                  s.dashed ? 2 : 1, GnuplotQuote(s.label)));
  }
  return clauses;
}

std::string Join(const std::vector<std::string>& parts, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) out += (i ? separator : "") + parts[i];
  return out;
}

// A category label as a quoted field of a gnuplot data row.
std::string DataLabel(const std::string& text) {
  std::string out = "\"";
  for (char c : text) out += (c == '"' || c == '\n') ? '\'' : c;
  return out + "\"";
}

std::string BarData(const BarChart& chart) {
  std::string out;
  for (std::size_t c = 0; c < chart.categories.size(); ++c) {
    out += DataLabel(chart.categories[c]);
    for (const auto& row : chart.values) {
      const double v = c < row.size() ? row[c] : std::numeric_limits<double>::quiet_NaN();
      out += std::isfinite(v) ? fmt::format(" {:.9g}", v) : std::string(" NaN");
    }
    out += "\n";
  }
  return out;
}

// Rows of "x y value" at cell centres, one block per iy (gnuplot's grid
// layout for `with image`); NaN stays NaN and gnuplot leaves it blank.
std::string ImageData(const ImagePlot& image) {
  std::string out;
  for (int iy = 0; iy < image.value.cols(); ++iy) {
    const double y = image.y_min_m + (iy + 0.5) * image.cell_size_m;
    for (int ix = 0; ix < image.value.rows(); ++ix) {
      const double x = image.x_min_m + (ix + 0.5) * image.cell_size_m;
      const float v = image.value(ix, iy);
      out += std::isfinite(v) ? fmt::format("{:.6g} {:.6g} {:.6g}\n", x, y, v)
                              : fmt::format("{:.6g} {:.6g} NaN\n", x, y);
    }
    out += "\n";
  }
  return out;
}

// The colour range: the requested one, or the finite values' (symmetric
// around 0 for errors); never of zero width.
std::pair<double, double> ColourRange(const ImagePlot& image) {
  if (image.range) return *image.range;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (Eigen::Index i = 0; i < image.value.size(); ++i) {
    const float v = image.value.data()[i];
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, static_cast<double>(v));
    hi = std::max(hi, static_cast<double>(v));
  }
  if (!std::isfinite(lo)) return {0.0, 1.0};
  if (image.palette == ImagePlot::Palette::kSignedError) {
    const double m = std::max({std::abs(lo), std::abs(hi), 1e-6});
    return {-m, m};
  }
  return hi > lo ? std::make_pair(lo, hi) : std::make_pair(lo - 0.5, hi + 0.5);
}

std::string PaletteCommand(ImagePlot::Palette palette) {
  if (palette == ImagePlot::Palette::kSignedError) {
    return "set palette defined (0 '#2166ac', 0.5 '#f7f7f7', 1 '#b2182b')\n";
  }
  return "set palette defined (0 '#440154', 0.25 '#3b528b', 0.5 '#21918c', 0.75 '#5ec962', "
         "1 '#fde725')\n";
}

// Ranges around the finite points (5 % margin) widened on the tighter axis
// to the plot's aspect, then one metre per metre: a nearly straight path
// stays readable instead of collapsing into a sliver.
std::string EqualAxes(const LinePlot& plot) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const PlotSeries& s : plot.series) {
    for (const Eigen::Vector2d& p : s.points) {
      if (!p.allFinite()) continue;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  if (!lo.allFinite()) return "set size ratio -1\n";
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  // The frame's own aspect, roughly: gnuplot's margins take about 20 % of each side.
  const double aspect = (0.8 * plot.height_px) / (0.8 * plot.width_px);
  double half_x = std::max(0.55 * (hi.x() - lo.x()), 0.5), half_y = std::max(0.55 * (hi.y() - lo.y()), 0.5);
  half_x = std::max(half_x, half_y / aspect);
  half_y = std::max(half_y, half_x * aspect);
  return fmt::format("set size ratio -1\nset xrange [{:.9g}:{:.9g}]\nset yrange [{:.9g}:{:.9g}]\n",
                     centre.x() - half_x, centre.x() + half_x, centre.y() - half_y, centre.y() + half_y);
}

}  // namespace

StatusOr<std::string> RenderSvg(const LinePlot& plot, const PlotOptions& options) {
  auto job = GnuplotJob::Create(options);
  if (!job.ok()) return job.status();
  auto clauses = LineClauses(*job, plot);
  if (!clauses.ok()) return clauses.status();
  std::string script = Preamble(*job, options, plot.width_px, plot.height_px, plot.title) +
                       Labels(plot.x_label, plot.y_label) +
                       (plot.equal_axes ? "set key below\n" : "set key top left box opaque\n");
  if (plot.equal_axes) script += EqualAxes(plot);
  if (clauses->empty()) {
    // Nothing to draw: the axes alone, around [0, 1].
    script += "set xrange [0:1]\nset yrange [0:1]\nplot NaN notitle\n";
  } else {
    script += "plot " + Join(*clauses, ", \\\n     ") + "\n";
  }
  return job->RunForSvg(script);
}

StatusOr<std::string> RenderSvg(const BarChart& chart, const PlotOptions& options) {
  auto job = GnuplotJob::Create(options);
  if (!job.ok()) return job.status();
  std::string script = Preamble(*job, options, chart.width_px, chart.height_px, chart.title) +
                       Labels("", chart.y_label) +
                       "set style data histogram\nset style histogram cluster gap 1\n"
                       "set style fill solid 0.85 border -1\nset boxwidth 0.9\n"
                       "set datafile missing 'NaN'\nset yrange [0:*]\nset key top right\n"
                       "set xtics rotate by -30\n";
  if (chart.categories.empty() || chart.values.empty()) {
    return job->RunForSvg(script + "set xrange [0:1]\nset yrange [0:1]\nplot NaN notitle\n");
  }
  CMAP_RETURN_IF_ERROR(job->WriteFile("bars.dat", BarData(chart)));
  std::vector<std::string> clauses;
  for (std::size_t s = 0; s < chart.values.size(); ++s) {
    const std::string label = s < chart.series_labels.size() ? chart.series_labels[s] : "";
    clauses.push_back(fmt::format("{} using {}{} lc rgb {} title {}",
                                  GnuplotQuote(job->Path("bars.dat")), s + 2,
                                  s == 0 ? ":xtic(1)" : "", GnuplotQuote(Colour("", s)),
                                  GnuplotQuote(label)));
  }
  return job->RunForSvg(script + "plot " + Join(clauses, ", \\\n     ") + "\n");
}

StatusOr<std::string> RenderSvg(const ImagePlot& image, const PlotOptions& options) {
  auto job = GnuplotJob::Create(options);
  if (!job.ok()) return job.status();
  const auto [lo, hi] = ColourRange(image);
  std::string script = Preamble(*job, options, image.width_px, image.height_px, image.title) +
                       Labels("x [m]", "y [m]") + PaletteCommand(image.palette) +
                       fmt::format("set cbrange [{:.9g}:{:.9g}]\nset cblabel {}\n", lo, hi,
                                   GnuplotQuote(image.colour_label)) +
                       "set size ratio -1\nset grid front\n";
  if (image.value.size() == 0 || image.cell_size_m <= 0.0) {
    return job->RunForSvg(script + "set xrange [0:1]\nset yrange [0:1]\nplot NaN notitle\n");
  }
  CMAP_RETURN_IF_ERROR(job->WriteFile("image.dat", ImageData(image)));
  const double x_max = image.x_min_m + image.value.rows() * image.cell_size_m;
  const double y_max = image.y_min_m + image.value.cols() * image.cell_size_m;
  script += fmt::format("set xrange [{:.9g}:{:.9g}]\nset yrange [{:.9g}:{:.9g}]\n", image.x_min_m,
                        x_max, image.y_min_m, y_max);
  return job->RunForSvg(script + "plot " + GnuplotQuote(job->Path("image.dat")) +
                        " using 1:2:3 with image notitle\n");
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

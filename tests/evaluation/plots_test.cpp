#include "evaluation/plots.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "synthetic_trajectories.h"

namespace cmap {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

int Count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (auto pos = text.find(needle); pos != std::string::npos; pos = text.find(needle, pos + 1))
    ++n;
  return n;
}

std::string Render(const LinePlot& plot) {
  auto svg = RenderSvg(plot);
  EXPECT_TRUE(svg.ok()) << svg.status().ToString();
  return svg.ok() ? *svg : "";
}

// The pixel vertices of the longest subpath ("M x,y L x,y ...") of the first
// <path> gnuplot stroked in `rgb` (its "rgb(  r,  g,  b)" spelling); the
// key's sample line may share that path as a subpath of two points.
std::vector<Eigen::Vector2d> PathPoints(const std::string& svg, const std::string& rgb) {
  const std::size_t at = svg.find("stroke='" + rgb + "'");
  if (at == std::string::npos) return {};
  const std::size_t begin = svg.find("d='", at) + 3;
  const std::string d = svg.substr(begin, svg.find('\'', begin) - begin);
  std::vector<Eigen::Vector2d> longest;
  for (std::size_t m = d.find('M'); m != std::string::npos;) {
    const std::size_t next = d.find('M', m + 1);
    std::string sub = d.substr(m, next == std::string::npos ? std::string::npos : next - m);
    for (char& c : sub) c = (c == 'M' || c == 'L' || c == ',') ? ' ' : c;
    std::istringstream in(sub);
    std::vector<Eigen::Vector2d> points;
    double x, y;
    while (in >> x >> y) points.emplace_back(x, y);
    if (points.size() > longest.size()) longest = points;
    m = next;
  }
  return longest;
}

TEST(RenderSvg, GnuplotDrawsEachNonEmptySeriesInItsColourWithEscapedLabels) {
  LinePlot plot{"errors & <drift>", "distance [m]", "error [m]", {}, false, 640, 400};
  plot.series.push_back({"run <1>", {{0, 0}, {10, 1}, {20, 0.5}}, "#1f77b4", false});
  plot.series.push_back({"empty series", {}, "", false});
  plot.series.push_back(DriftLine(20.0, 2.0));
  const std::string svg = Render(plot);
  EXPECT_THAT(svg, HasSubstr("<svg"));
  EXPECT_THAT(svg, HasSubstr("width=\"640\" height=\"400\""));
  EXPECT_THAT(svg, HasSubstr("</svg>"));
  EXPECT_THAT(svg, HasSubstr("Produced by GNUPLOT"));
  EXPECT_EQ(PathPoints(svg, "rgb( 31, 119, 180)").size(), 3u);
  EXPECT_GE(Count(svg, "stroke-dasharray"), 2);  // the drift line and its key sample
  EXPECT_THAT(svg, HasSubstr("errors &amp; &lt;drift"));
  EXPECT_THAT(svg, HasSubstr("run &lt;1"));
  EXPECT_THAT(svg, Not(HasSubstr("run <1")));
  EXPECT_THAT(svg, Not(HasSubstr("empty series")));  // neither drawn nor listed
}

TEST(RenderSvg, PointsLandInsideThePlotAndKeepTheirOrder) {
  LinePlot plot{"", "", "", {{"s", {{0, 0}, {5, 2}, {10, 1}}, "#d62728", false}}, false, 640, 400};
  const auto px = PathPoints(Render(plot), "rgb(214,  39,  40)");
  ASSERT_EQ(px.size(), 3u);
  for (const auto& p : px) {
    EXPECT_GT(p.x(), 0.0);
    EXPECT_LT(p.x(), 640.0);
    EXPECT_GT(p.y(), 0.0);
    EXPECT_LT(p.y(), 400.0);
  }
  EXPECT_LT(px[0].x(), px[1].x());
  EXPECT_LT(px[1].y(), px[2].y());  // higher value, smaller SVG y
  EXPECT_LT(px[2].y(), px[0].y());
}

TEST(RenderSvg, EqualAxesKeepMetresSquare) {
  LinePlot plot{"", "x [m]", "y [m]", {{"path", {{0, 0}, {10, 0}, {10, 1}}, "#2ca02c", false}}, true,
                720, 480};
  const auto px = PathPoints(Render(plot), "rgb( 44, 160,  44)");
  ASSERT_EQ(px.size(), 3u);
  const double px_per_m_x = (px[1].x() - px[0].x()) / 10.0;
  const double px_per_m_y = (px[1].y() - px[2].y()) / 1.0;
  EXPECT_NEAR(px_per_m_x, px_per_m_y, 0.02 * px_per_m_x);
}

TEST(RenderSvg, EmptyPlotIsStillADocument) {
  const std::string svg = Render(LinePlot{});
  EXPECT_THAT(svg, HasSubstr("</svg>"));
  EXPECT_THAT(svg, Not(HasSubstr("nan")));
}

TEST(RenderSvg, AMissingGnuplotIsAFailureNamingTheInstall) {
  PlotOptions options;
  options.gnuplot_binary = "/nonexistent/gnuplot";
  auto svg = RenderSvg(LinePlot{}, options);
  ASSERT_FALSE(svg.ok());
  EXPECT_EQ(svg.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(svg.status().message(), HasSubstr("gnuplot-nox"));
}

TEST(RenderSvg, AFailingGnuplotIsAnInternalError) {
  PlotOptions options;
  options.gnuplot_binary = "false";
  auto svg = RenderSvg(LinePlot{}, options);
  ASSERT_FALSE(svg.ok());
  EXPECT_EQ(svg.status().code(), StatusCode::kInternal);
}

TEST(RenderSvg, BarChartListsItsSeriesAndCategories) {
  BarChart chart{"MAE", "MAE [m]", {"reu1 x", "reu1 y"}, {"odometry", "optimised"},
                 {{0.5, 0.25}, {0.1, NAN}}, 640, 400};
  auto svg = RenderSvg(chart);
  ASSERT_TRUE(svg.ok()) << svg.status().ToString();
  for (const char* text : {"odometry", "optimised", "reu1 x", "reu1 y", "MAE [m]"})
    EXPECT_THAT(*svg, HasSubstr(text));
  EXPECT_THAT(*svg, HasSubstr("rgb( 31, 119, 180)"));  // the first series' fill
  EXPECT_THAT(*svg, HasSubstr("rgb(255, 127,  14)"));  // the second's
}

TEST(RenderSvg, ImagePlotEmbedsItsRasterAndColourBox) {
  ImagePlot image;
  image.title = "height";
  image.colour_label = "height [m]";
  image.cell_size_m = 0.5;
  image.value = Eigen::MatrixXf::Random(8, 6);
  image.value(2, 3) = NAN;
  auto svg = RenderSvg(image);
  ASSERT_TRUE(svg.ok()) << svg.status().ToString();
  EXPECT_THAT(*svg, HasSubstr("xlink:href='data:image/png;base64,"));
  EXPECT_THAT(*svg, HasSubstr("height [m]"));
}

TEST(PlotSeries, ErrorDriftAndPathSeriesHoldTheData) {
  const Trajectory gt = cmap::testing::StraightLine(3);
  Trajectory est = gt;
  for (auto& p : est) p.T_world_body.translation.y() += 0.5;
  const auto errors = EvaluateTrajectory(gt, est, {});
  ASSERT_TRUE(errors.ok());
  const PlotSeries error_series = ErrorSeries(*errors, "est");
  ASSERT_EQ(error_series.points.size(), 3u);
  EXPECT_NEAR(error_series.points[2].x(), 2.0, 1e-12);
  EXPECT_NEAR(error_series.points[2].y(), 0.5, 1e-12);

  const PlotSeries drift = DriftLine(250.0, 2.0);
  EXPECT_TRUE(drift.dashed);
  ASSERT_EQ(drift.points.size(), 2u);
  EXPECT_NEAR(drift.points[1].y(), 5.0, 1e-12);
  EXPECT_EQ(drift.label, "2 % of distance");

  const PlotSeries path = PathSeries(est, "est");
  ASSERT_EQ(path.points.size(), 3u);
  EXPECT_NEAR(path.points[1].x(), 1.0, 1e-12);
  EXPECT_NEAR(path.points[1].y(), 0.5, 1e-12);
}

}  // namespace
}  // namespace cmap

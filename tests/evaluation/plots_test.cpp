#include "evaluation/plots.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <regex>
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

// True when every element is closed in order (the XML-ish check the plots
// need: no stray '<' or '&' from a label, no unbalanced tag).
bool TagsBalance(const std::string& svg) {
  std::vector<std::string> open;
  const std::regex tag(R"(<(/?)([A-Za-z?][^\s/>]*)[^>]*?(/?)>)");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), tag); it != std::sregex_iterator();
       ++it) {
    const std::string name = (*it)[2];
    if (name.front() == '?' || (*it)[3] == "/") continue;
    if ((*it)[1] == "/") {
      if (open.empty() || open.back() != name) return false;
      open.pop_back();
    } else {
      open.push_back(name);
    }
  }
  return open.empty() && Count(svg, "<") == Count(svg, ">");
}

// Pixel coordinates of the n-th <polyline>.
std::vector<Eigen::Vector2d> PolylinePoints(const std::string& svg, int n) {
  std::size_t pos = 0;
  for (int i = 0; i <= n; ++i) pos = svg.find("<polyline", pos + 1);
  const std::size_t begin = svg.find("points=\"", pos) + 8;
  std::istringstream in(svg.substr(begin, svg.find('"', begin) - begin));
  std::vector<Eigen::Vector2d> points;
  double x, y;
  char comma;
  while (in >> x >> comma >> y) points.emplace_back(x, y);
  return points;
}

TEST(RenderSvg, OnePolylinePerNonEmptySeries) {
  LinePlot plot{"errors & <drift>", "distance [m]", "error [m]", {}, false, 640, 400};
  plot.series.push_back({"run <1>", {{0, 0}, {10, 1}, {20, 0.5}}, "", false});
  plot.series.push_back({"empty", {}, "", false});
  plot.series.push_back(DriftLine(20.0, 2.0));
  const std::string svg = RenderSvg(plot);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_THAT(svg, HasSubstr("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"640\""));
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  EXPECT_EQ(Count(svg, "<polyline"), 2);
  EXPECT_EQ(Count(svg, "stroke-dasharray"), 2);  // the drift line and its legend entry
  EXPECT_THAT(svg, HasSubstr("errors &amp; &lt;drift&gt;"));
  EXPECT_THAT(svg, HasSubstr("run &lt;1&gt;"));
  EXPECT_THAT(svg, Not(HasSubstr("run <1>")));
  EXPECT_TRUE(TagsBalance(svg)) << svg;
}

TEST(RenderSvg, PointsLandInsideThePlotAndKeepTheirOrder) {
  LinePlot plot{"", "", "", {{"s", {{0, 0}, {5, 2}, {10, 1}}, "", false}}, false, 640, 400};
  const auto px = PolylinePoints(RenderSvg(plot), 0);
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
  LinePlot plot{"", "x [m]", "y [m]", {{"path", {{0, 0}, {10, 0}, {10, 1}}, "", false}}, true, 720,
                480};
  const auto px = PolylinePoints(RenderSvg(plot), 0);
  ASSERT_EQ(px.size(), 3u);
  const double px_per_m_x = (px[1].x() - px[0].x()) / 10.0;
  const double px_per_m_y = (px[1].y() - px[2].y()) / 1.0;
  EXPECT_NEAR(px_per_m_x, px_per_m_y, 0.02);
}

TEST(RenderSvg, EmptyPlotIsStillADocument) {
  const std::string svg = RenderSvg(LinePlot{});
  EXPECT_EQ(Count(svg, "<polyline"), 0);
  EXPECT_TRUE(TagsBalance(svg)) << svg;
  EXPECT_THAT(svg, Not(HasSubstr("nan")));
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

// The page (html.cpp) and the 3-D view's data (scene.cpp).
#include "report/html.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "report/scene.h"

namespace cmap::report {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

TEST(EscapeHtml, EscapesEveryMarkupCharacter) {
  EXPECT_EQ(EscapeHtml("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
}

TEST(InlineSvg, DropsThePrologueAndScopesEveryIdAndReference) {
  const std::string svg =
      "<?xml version=\"1.0\"?>\n<!DOCTYPE svg>\n<svg width=\"10\">\n<g id=\"gnuplot_canvas\">"
      "<path id='gpPt0'/><use xlink:href='#gpPt0'/><g filter=\"url(#textbox)\"/></g></svg>";
  const std::string out = InlineSvg(svg, "fig1");
  EXPECT_EQ(out.rfind("<svg class=\"plot-svg\" width=\"10\">", 0), 0u) << out;
  EXPECT_THAT(out, HasSubstr("id=\"fig1-gnuplot_canvas\""));
  EXPECT_THAT(out, HasSubstr("id='fig1-gpPt0'"));
  EXPECT_THAT(out, HasSubstr("href='#fig1-gpPt0'"));
  EXPECT_THAT(out, HasSubstr("url(#fig1-textbox)"));
  EXPECT_THAT(out, Not(HasSubstr("DOCTYPE")));
}

TEST(RenderPage, HoldsEachFigureTheTableAndTheViewAsTheBrowserTestExpects) {
  Page page;
  page.run_dir = "out/<run>";
  page.command = "map";
  RobotResult robot;
  robot.run = {"reu1", 0, "reu1/estimate.tum", 0.5, true, 4, 2, std::nullopt};
  robot.estimate_errors.ate_rmse_m = 0.125;
  robot.odometry_errors.ate_rmse_m = 0.5;
  page.robots = {robot};
  page.trajectory_figures = {{"paths-reu1", "caption & more", "<svg><path id='a'/></svg>"}};
  page.elevation_notes = {"no elevation map"};
  page.scene_script = "window.CMAP_SCENE = {};\n";
  const std::string html = RenderPage(page);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_THAT(html, HasSubstr("<figure class=\"plot\" id=\"fig-paths-reu1\">"));
  EXPECT_THAT(html, HasSubstr("id='paths-reu1-a'"));
  EXPECT_THAT(html, HasSubstr("caption &amp; more"));
  EXPECT_THAT(html, HasSubstr("out/&lt;run&gt;"));
  EXPECT_THAT(html, HasSubstr("<td>0.500</td><td>0.125</td>"));  // ATE odometry, optimised
  EXPECT_THAT(html, HasSubstr("<td>4</td><td>2</td>"));            // separators, loop closures
  EXPECT_THAT(html, HasSubstr("<p class=\"absent\">no elevation map</p>"));
  EXPECT_THAT(html, HasSubstr("<canvas id=\"cloud-view\">"));
  EXPECT_THAT(html, HasSubstr("<script src=\"three/three.min.js\">"));
  EXPECT_THAT(html, HasSubstr("THREE.OrbitControls"));
  EXPECT_THAT(html, Not(HasSubstr("http://")));  // nothing from a network (the SVG namespace aside)
}

TEST(Base64, MatchesRfc4648TestVectors) {
  const std::pair<std::string, std::string> vectors[] = {
      {"", ""}, {"f", "Zg=="}, {"fo", "Zm8="}, {"foo", "Zm9v"}, {"foob", "Zm9vYg=="},
      {"fooba", "Zm9vYmE="}, {"foobar", "Zm9vYmFy"}};
  for (const auto& [in, out] : vectors) EXPECT_EQ(Base64(in.data(), in.size()), out) << in;
}

TEST(SceneScript, CentresTheDataAndCannotCloseItsScriptElement) {
  RobotResult robot;
  robot.run.name = "</script><b>";
  for (int i = 0; i < 5; ++i) {
    robot.groundtruth.push_back({static_cast<double>(i), Pose3(Eigen::Quaterniond::Identity(),
                                                               Eigen::Vector3d(100.0 + i, 50.0, 2.0))});
  }
  CloudSample cloud;
  cloud.xyz_in_world.resize(3, 3);
  cloud.xyz_in_world << 101, 103, NAN, 50, 50, 0, 2, 4, 0;
  cloud.rgb.setZero(3, 3);
  cloud.total_points = 3;
  const std::string script = SceneScript({robot}, cloud, 3);
  EXPECT_THAT(script, Not(HasSubstr("</script>")));
  EXPECT_THAT(script, HasSubstr("<\\/script>"));
  EXPECT_THAT(script, HasSubstr("\"origin\":[102.0,50.0,3.0]"));  // of the two finite points
  EXPECT_THAT(script, HasSubstr("\"count\":2"));
  // 5 poses at most 3 kept: 0, 2, 4 (the last always), relative to the origin.
  EXPECT_THAT(script, HasSubstr("[-2.0,0.0,-1.0,0.0,0.0,-1.0,2.0,0.0,-1.0]"));
}

}  // namespace
}  // namespace cmap::report

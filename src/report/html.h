// The report page, index.html: one HTML5 document with the per-robot table,
// the figures inline (gnuplot's SVG, its ids scoped per figure so that
// figures never share one), and the 3-D view's canvas and scripts. The only
// files it loads are three/three.min.js and three/OrbitControls.js beside it
// (copied there by WriteReport), so it opens offline from file://.
//
// DOM contract (the browser test relies on it): every figure is
// <figure class="plot" id="fig-<Figure::id>"> holding one <svg>; the 3-D
// view is <canvas id="cloud-view">; an absent part is <p class="absent">.
// Pure function; thread-safe.
#pragma once

#include <string>
#include <vector>

#include "report/figures.h"
#include "report/robot_results.h"

namespace cmap::report {

struct Page {
  std::string run_dir;
  std::string command;  // "swarm" or "map"
  std::string dataset;
  std::vector<RobotResult> robots;
  std::vector<Figure> trajectory_figures;
  std::vector<Figure> elevation_figures;
  std::vector<std::string> elevation_notes;  // shown when something is absent
  std::string cloud_caption;                 // what the 3-D view holds
  std::string scene_script;                  // scene.h's SceneScript
};

std::string RenderPage(const Page& page);

// `text` with & < > " ' as character references.
std::string EscapeHtml(const std::string& text);

// gnuplot's SVG made fit for inlining: the XML declaration and DOCTYPE
// dropped, every id (and each reference to one: href='#...', url(#...))
// prefixed with `prefix` + "-", and class="plot-svg" on the root.
std::string InlineSvg(const std::string& svg, const std::string& prefix);

}  // namespace cmap::report

#include "report/html.h"

#include <fmt/format.h>

#include <cmath>

#include "report/scene.h"

namespace cmap::report {
namespace {

constexpr const char* kStyle = R"CSS(
body { font-family: sans-serif; margin: 1.5em auto; max-width: 1600px; padding: 0 1em; color: #222; }
h1 { margin-bottom: 0.2em; } .meta { color: #555; margin-top: 0; }
table { border-collapse: collapse; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; text-align: right; }
th { background: #f0f0f0; } td:first-child, th:first-child { text-align: left; }
.grid { display: flex; flex-wrap: wrap; gap: 1em; }
figure.plot { margin: 0; border: 1px solid #e5e5e5; padding: 0.5em; background: #fff; }
figure.plot figcaption { font-size: 0.85em; color: #444; max-width: 700px; }
svg.plot-svg { max-width: 100%; height: auto; display: block; }
#cloud-view { width: 100%; height: 600px; border: 1px solid #ccc; display: block; }
.absent { color: #8a4b00; } .controls label { margin-right: 1em; }
)CSS";

std::string Number(double value, int decimals) {
  return std::isfinite(value) ? fmt::format("{:.{}f}", value, decimals) : std::string("&ndash;");
}

// "before &rarr; after" of one figure.
std::string Change(double before, double after, int decimals) {
  return Number(before, decimals) + " &rarr; " + Number(after, decimals);
}

std::string Cell(const std::string& content) { return "<td>" + content + "</td>"; }

std::string RobotRow(const RobotResult& r) {
  const TrajectoryErrors& o = r.odometry_errors;
  const TrajectoryErrors& e = r.estimate_errors;
  std::string row = "<tr>" + Cell(EscapeHtml(r.run.name) + (r.own_alignment ? " *" : ""));
  if (!r.scored) {
    for (int i = 0; i < 11; ++i) row += Cell("&ndash;");
    row += Cell(std::to_string(r.run.separators)) + Cell(std::to_string(r.run.loop_closures));
    row += Cell(r.run.bytes_sent ? fmt::format("{}", *r.run.bytes_sent) : "&ndash; (one process)");
    return row + "</tr>\n";
  }
  row += Cell(Number(e.distance_m, 1)) + Cell(Number(o.ate_rmse_m, 3)) + Cell(Number(e.ate_rmse_m, 3));
  row += Cell(Change(o.rot_rmse_deg, e.rot_rmse_deg, 2));
  for (int a = 0; a < 3; ++a) row += Cell(Change(o.mae_xyz_m[a], e.mae_xyz_m[a], 3));
  for (int a = 0; a < 3; ++a) row += Cell(Change(o.mse_xyz_m2[a], e.mse_xyz_m2[a], 4));
  row += Cell(Change(o.drift_percent, e.drift_percent, 2));
  row += Cell(std::to_string(r.run.separators)) + Cell(std::to_string(r.run.loop_closures));
  row += Cell(r.run.bytes_sent ? fmt::format("{}", *r.run.bytes_sent) : "&ndash; (one process)");
  return row + "</tr>\n";
}

std::string RobotTable(const std::vector<RobotResult>& robots) {
  std::string out =
      "<table id=\"robot-table\">\n<tr><th>robot</th><th>distance [m]</th><th>ATE odometry [m]</th>"
      "<th>ATE optimised [m]</th><th>rotation RMSE [deg]</th><th>MAE x [m]</th><th>MAE y [m]</th>"
      "<th>MAE z [m]</th><th>MSE x [m&sup2;]</th><th>MSE y [m&sup2;]</th><th>MSE z [m&sup2;]</th>"
      "<th>drift [% of distance]</th><th>separators</th><th>loop closures</th><th>bytes sent</th></tr>\n";
  for (const RobotResult& r : robots) out += RobotRow(r);
  return out + "</table>\n";
}

std::string Figures(const std::vector<Figure>& figures) {
  std::string out = "<div class=\"grid\">\n";
  for (const Figure& f : figures) {
    out += fmt::format("<figure class=\"plot\" id=\"fig-{0}\">\n{1}<figcaption>{2}</figcaption></figure>\n",
                       f.id, InlineSvg(f.svg, f.id), EscapeHtml(f.caption));
  }
  return out + "</div>\n";
}

std::string Notes(const std::vector<std::string>& notes) {
  std::string out;
  for (const std::string& n : notes) out += "<p class=\"absent\">" + EscapeHtml(n) + "</p>\n";
  return out;
}

std::string ViewSection(const Page& page) {
  return "<section id=\"view3d\"><h2>3-D view</h2>\n<canvas id=\"cloud-view\"></canvas>\n"
         "<div class=\"controls\"><label><input type=\"checkbox\" id=\"show-points\" checked> points</label>"
         "<label><input type=\"checkbox\" id=\"show-groundtruth\" checked> ground truth (black)</label>"
         "<label><input type=\"checkbox\" id=\"show-odometry\" checked> odometry (dashed)</label>"
         "<label><input type=\"checkbox\" id=\"show-optimised\" checked> optimised</label></div>\n"
         "<p>" + EscapeHtml(page.cloud_caption) +
         " Drag to turn, scroll to zoom, right-drag to pan. Paths use each robot's colour, as the points do.</p>\n"
         "</section>\n";
}

// Replaces every `from` in `text` by `to`.
void ReplaceAll(std::string* text, const std::string& from, const std::string& to) {
  for (std::size_t pos = text->find(from); pos != std::string::npos; pos = text->find(from, pos + to.size())) {
    text->replace(pos, from.size(), to);
  }
}

}  // namespace

std::string EscapeHtml(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string InlineSvg(const std::string& svg, const std::string& prefix) {
  std::string out = svg.substr(std::min(svg.find("<svg"), svg.size()));
  for (const char* quote : {"'", "\""}) {
    ReplaceAll(&out, fmt::format("id={}", quote), fmt::format("id={}{}-", quote, prefix));
    ReplaceAll(&out, fmt::format("href={}#", quote), fmt::format("href={}#{}-", quote, prefix));
  }
  ReplaceAll(&out, "url(#", "url(#" + prefix + "-");
  if (out.rfind("<svg", 0) == 0) out.insert(4, " class=\"plot-svg\"");
  return out;
}

std::string RenderPage(const Page& page) {
  std::string html = fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
      "<title>CMAP report: {0}</title>\n<style>{1}</style>\n</head>\n<body>\n"
      "<h1>CMAP report</h1>\n<p class=\"meta\">run <code>{0}</code> (cmap {2}) on dataset <code>{3}</code></p>\n",
      EscapeHtml(page.run_dir), kStyle, EscapeHtml(page.command), EscapeHtml(page.dataset));
  html += "<section id=\"robots\"><h2>Robots</h2>\n" + RobotTable(page.robots) +
          "<p>Odometry: dead reckoning from the true start pose. Optimised: the team's estimate after one "
          "rigid alignment of the whole team onto ground truth (* a robot without separators, aligned "
          "on its own). &rarr; reads odometry &rarr; optimised; both at the estimate's keyframes.</p>\n</section>\n";
  html += "<section id=\"trajectories\"><h2>Paths and errors</h2>\n" + Figures(page.trajectory_figures) + "</section>\n";
  html += "<section id=\"elevation\"><h2>Elevation map</h2>\n" + Notes(page.elevation_notes) +
          Figures(page.elevation_figures) + "</section>\n";
  html += ViewSection(page);
  html += "<script src=\"three/three.min.js\"></script>\n<script src=\"three/OrbitControls.js\"></script>\n";
  html += "<script>\n" + page.scene_script + "</script>\n<script>" + ViewerScript() + "</script>\n";
  return html + "</body>\n</html>\n";
}

}  // namespace cmap::report

// The run report: what a user opens first after `cmap swarm --out OUT` or
// `cmap map --out OUT`. WriteReport reads the run (OUT/summary.json, see
// run_summary.h, and each robot's estimate.tum), the recording it ran on
// (for the ground truth) and the team map files when the run wrote them,
// and writes OUT/report/:
//   index.html             the page (html.h): per-robot table, the plots
//                          (figures.h, drawn by gnuplot), the 3-D view
//   three/three.min.js     copied from Debian's libjs-three, with
//   three/OrbitControls.js its orbit controls, so the page opens offline
//
// The team map is looked for in OUT/map/ (`cmap map`), else in
// OUT/<robot>/map/ of the first robot that has one (every peer of
// `cmap swarm` builds the whole team's map): cloud.ply for the 3-D view,
// elevation.tif (and elevation_odometry.tif) for the elevation figures,
// scored against the dataset's groundtruth_elevation. What is absent is
// said on the page and in ReportResult::notes; only the trajectories are
// required.
//
// Runs gnuplot (evaluation/plots.h) once per figure. Not thread-safe for
// the same OUT (it replaces OUT/report/); distinct runs are independent.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "common/status.h"
#include "evaluation/plots.h"

namespace cmap::report {

// All settings of the report; defaults live here only.
struct ReportOptions {
  std::string data_dir;  // the recording; empty: the one summary.json names
  std::string three_js_dir = "/usr/share/javascript/three";  // Debian's libjs-three
  std::size_t max_cloud_points = 150000;  // points in the 3-D view (the page grows 16 B each)
  std::size_t max_path_points = 3000;     // per trajectory in the 3-D view
  int max_elevation_side_cells = 300;     // elevation figures' cells per side
  double drift_line_percent = 2.0;        // the error plot's reference line
  PlotOptions plots;

  // kInvalidArgument naming the first bad field: a zero count or side, a
  // negative or non-finite drift line.
  Status Validate() const;
};

struct ReportResult {
  std::string index_html;          // OUT/report/index.html
  std::vector<std::string> figure_ids;  // every <figure id="fig-..."> on the page, in order
  std::size_t cloud_points_shown = 0;
  std::size_t cloud_points_total = 0;   // 0: no cloud.ply
  std::vector<std::string> notes;       // what is absent or unreadable
};

// index.html is written last, so a failure leaves no new page. Fails when the options are invalid, summary.json is
// missing or malformed, the dataset cannot be read or names no robot of the
// run, an estimate cannot be read or matches no ground-truth stamp,
// three.js is not in three_js_dir (scripts/deps.sh installs libjs-three),
// gnuplot fails, or a file cannot be written.
StatusOr<ReportResult> WriteReport(const std::string& run_dir, const ReportOptions& options);

}  // namespace cmap::report

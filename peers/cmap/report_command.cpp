// `cmap report --run OUT`: the page a user opens after `cmap swarm --out OUT`
// or `cmap map --out OUT` (src/report/report.h): OUT/report/index.html with
// the per-robot table, the plots and a 3-D view, openable offline.
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cmap/commands.h"
#include "report/report.h"

namespace cmap::cli {
namespace {

struct ReportArgs {
  std::string run_dir;
  report::ReportOptions options;
};

int RunReport(const ReportArgs& args) {
  auto result = report::WriteReport(args.run_dir, args.options);
  if (!result.ok()) {
    std::cerr << "cmap report: " << result.status().ToString() << "\n";
    return result.status().code() == StatusCode::kInvalidArgument ? 2 : 1;
  }
  for (const std::string& note : result->notes) std::cerr << "cmap report: note: " << note << "\n";
  fmt::print("{} figures, {} of {} cloud points in the 3-D view\n", result->figure_ids.size(),
             result->cloud_points_shown, result->cloud_points_total);
  fmt::print("{}\n", result->index_html);
  return 0;
}

}  // namespace

void RegisterReportCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand("report", "Write OUT/report/index.html for a cmap swarm or cmap map run");
  cmd->add_option("--run", args->run_dir, "the run's output folder (cmap swarm --out / cmap map --out)")->required();
  cmd->add_option("--data", args->options.data_dir, "the recording (default: the one the run recorded)");
  cmd->add_option("--max-points", args->options.max_cloud_points, "points of the global cloud in the 3-D view")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--drift-line", args->options.drift_line_percent,
                  "drift reference line in the error plot [% of distance]")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--three-js", args->options.three_js_dir, "folder of three.min.js (Debian libjs-three)")
      ->capture_default_str();
  cmd->add_option("--gnuplot", args->options.plots.gnuplot_binary, "gnuplot to run")->capture_default_str();
  cmd->callback([args, &exit_code] { exit_code = RunReport(*args); });
}

}  // namespace cmap::cli

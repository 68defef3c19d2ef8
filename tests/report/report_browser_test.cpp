// `cmap report` end to end, as a user meets it: 30 s of lunar_team simulated,
// `cmap map --out`, `cmap report --run`, and the page opened in headless
// Chromium by browser_test.mjs (playwright-core from npm, installed by
// scripts/deps.sh into tests/report/node_modules). Fails, never skips, when
// Chromium, node or playwright-core is missing. The screenshots stay in
// build/test_report_browser/.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "simulation/simulator.h"
#include "test_paths.h"

namespace cmap {
namespace {

namespace fs = std::filesystem;

using cmap::testing::CmapBinary;

// Kept after the test (under the build folder) to look at when it fails.
fs::path Screenshots() { return CmapBinary().parent_path().parent_path() / "test_report_browser"; }

// This process's folder, removed when it ends.
const fs::path& Dir() {
  static const cmap::testing::ScratchDir dir("cmap_report_browser_test");
  return dir.path();
}

// Runs `command` with stderr folded in; its exit status and output.
std::pair<int, std::string> Shell(const std::string& command) {
  std::string out;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return {-1, "popen failed"};
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// 30 s of lunar_team on a 200 m world, as map_command_team_map_test makes it
// (there 40 s): short, since the page is under test here, not the team; a
// robot not yet in the team is drawn aligned on its own.
void Simulate(const fs::path& data) {
  auto scenario = sim::LoadScenario((cmap::testing::SourceDir() / "configs/scenarios/lunar_team.yaml").string());
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  scenario->duration_s = 30.0;
  scenario->world.size_m = 200;
  sim::SimulationOptions options;
  options.out_dir = data.string();
  ASSERT_TRUE(sim::RunSimulation(*scenario, options).ok());
}

TEST(ReportBrowser, EveryPlotAndTheThreeDViewRenderInChromiumWithoutErrors) {
  const fs::path source = cmap::testing::SourceDir();
  ASSERT_TRUE(fs::exists(source / "tests/report/node_modules/playwright-core"))
      << "playwright-core is not installed: run scripts/deps.sh";
  ASSERT_TRUE(fs::exists("/usr/bin/chromium")) << "Chromium is not installed: run scripts/deps.sh";
  Simulate(Dir() / "data");
  const auto [map_status, map_out] =
      Shell(CmapBinary().string() + " map --data " + (Dir() / "data").string() + " --peer-configs " +
          (source / "configs/peers").string() + " --json --out " + (Dir() / "out").string());
  ASSERT_EQ(map_status, 0) << map_out;
  const auto [report_status, report_out] = Shell(CmapBinary().string() + " report --run " + (Dir() / "out").string());
  ASSERT_EQ(report_status, 0) << report_out;
  const fs::path index = Dir() / "out" / "report" / "index.html";
  ASSERT_TRUE(fs::exists(index)) << report_out;
  EXPECT_TRUE(fs::exists(Dir() / "out" / "report" / "three" / "three.min.js"));

  std::string figures = " error-distance mae-position mae-rotation elevation-optimised-poses "
                        "elevation-error-optimised-poses";
  for (const char* robot : {"reu1", "reu2", "reu3"}) figures += std::string(" paths-") + robot;
  const auto [browser_status, browser_out] =
      Shell("node " + (source / "tests/report/browser_test.mjs").string() + " " + index.string() + " " +
          Screenshots().string() + figures);
  std::printf("%s\n", browser_out.c_str());
  EXPECT_EQ(browser_status, 0) << browser_out;
}

}  // namespace
}  // namespace cmap

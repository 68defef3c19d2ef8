// Running the `cmap` binary as a user does, for tests that judge a command end to end:
// a shortened lunar_team recording to run it on, and the command's JSON read back from
// its log. A command that fails or outlives its deadline fails the calling test.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "peer_team.h"  // testing::BinaryDir, testing::WaitFor
#include "peers/swarm/process.h"
#include "simulation/simulator.h"
#include "test_paths.h"

namespace cmap::peers {

namespace fs = std::filesystem;

// lunar_team cut to `duration_s` on a 200 m world (without ground truth
// when `groundtruth` is false, as a real recording may be), written into
// `dir`, which must not exist yet (a folder inside a testing::ScratchDir).
inline fs::path SimulateLunarTeam(const fs::path& dir, double duration_s, bool groundtruth = true) {
  EXPECT_FALSE(fs::exists(dir)) << dir << " is there already";
  auto scenario = sim::LoadScenario(
      (cmap::testing::SourceDir() / "configs/scenarios/lunar_team.yaml").string());
  EXPECT_TRUE(scenario.ok()) << scenario.status().ToString();
  scenario->duration_s = duration_s;
  scenario->recording.groundtruth = groundtruth;
  scenario->world.size_m = 200;
  sim::SimulationOptions options;
  options.out_dir = dir.string();
  options.num_threads = 1;
  EXPECT_TRUE(sim::RunSimulation(*scenario, options).ok());
  return dir;
}

// `cmap <argv>`'s one JSON line, or null (after a failure naming the log).
inline nlohmann::json RunCmapJson(std::vector<std::string> argv, const fs::path& log) {
  fs::remove(log);
  argv.insert(argv.begin(), (testing::BinaryDir() / "bin" / "cmap").string());
  auto child = ChildProcess::Spawn(argv, log.string());
  EXPECT_TRUE(child.ok()) << child.status().ToString();
  if (!child.ok()) return nullptr;
  // About 13 s when healthy; a team that stops converging must fail, not hang.
  if (!testing::WaitFor([&] { return !child->Running(); }, 240.0)) {
    ADD_FAILURE() << "cmap " << argv[1] << " still running after 240 s; see " << log;
    child->Stop(1.0);
    return nullptr;
  }
  EXPECT_EQ(child->ExitStatus(), 0) << "see " << log;
  // The JSON runs from the first line that opens an object to the end (one
  // line for cmap map, indented for cmap swarm).
  std::ifstream in(log);
  std::string text, json;
  for (std::string line; std::getline(in, line);) {
    if (json.empty() && !(!line.empty() && line.front() == '{')) {
      text += line + "\n";
      continue;
    }
    json += line + "\n";
  }
  auto j = nlohmann::json::parse(json, nullptr, false);
  if (!json.empty() && !j.is_discarded()) return j;
  ADD_FAILURE() << "no JSON in " << log << ":\n" << text.substr(text.size() > 3000 ? text.size() - 3000 : 0);
  return nullptr;
}

// `cmap map ... --json` with the shipped peer configs, on one thread.
inline nlohmann::json RunCmapMap(const fs::path& data, const fs::path& log, const fs::path& out = {}) {
  std::vector<std::string> argv = {"map", "--data", data.string(), "--peer-configs",
                                   (cmap::testing::SourceDir() / "configs/peers").string(), "--threads", "1", "--json"};
  if (!out.empty()) argv.insert(argv.end(), {"--out", out.string()});
  return RunCmapJson(std::move(argv), log);
}

}  // namespace cmap::peers

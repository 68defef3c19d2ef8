// A team of cmap-peer processes for multi-process tests: writes each
// robot's config into a fresh directory under the build tree, starts,
// kills and stops peers by pid (ChildProcess), and reads their status.json.
// Every process it started is stopped when it goes out of scope. And
// SurvivorsGap, the reference for a team that lost robots (killed, or cut
// off by a partition).
#pragma once

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "consensus/team.h"
#include "graph/chi2.h"
#include "graph/pose_graph_solver.h"
#include "io/g2o_io.h"
#include "io/trajectory_io.h"
#include "peers/swarm/process.h"
#include "peers/swarm/scenario.h"
#include "peers/swarm/swarm_report.h"
#include "peers/swarm/team_data.h"
#include "test_paths.h"
#include "wait_for.h"

namespace cmap::peers::testing {

// The build tree: test executables live in <build>/tests (cmap_test), so it
// is found from the running executable whatever the working directory.
inline std::filesystem::path BinaryDir() {
  return std::filesystem::read_symlink("/proc/self/exe").parent_path().parent_path();
}

// Blocks world split into `robots` robots, prepared under test_peers/`name`.
inline TeamData SplitBlocks(const std::string& name, int robots) {
  SwarmScenario s;
  s.g2o_file = cmap::testing::SharedData("multirobot_distributed_mapper/blocks_world/4robots/fullGraph.g2o").string();
  s.split_robots = robots;
  auto data = PrepareTeamData(s, "", (BinaryDir() / "test_peers" / name).string());
  EXPECT_TRUE(data.ok()) << data.status().ToString();
  return data.ok() ? std::move(*data) : TeamData{};
}

// The relative chi2 gap of the estimates (estimate.g2o in out_dir(r)) of
// every robot of `data` not in `gone`, on the graph they can still use:
// consensus::SurvivorsGraph with what their status.json says they hold of
// the robots gone (held_poses: last published poses, or those stage-2
// corrections gave). Held poses pin the frame together with the gauge
// holder's anchor (the lowest remaining robot's lowest vertex), so the
// reference fixes that anchor too; without held poses the graph is
// gauge-free. 1.0 when a file cannot be read.
inline double SurvivorsGap(const TeamData& data, const std::set<RobotId>& gone,
                           const std::function<std::string(RobotId)>& out_dir) {
  std::map<Key, Pose3> held, estimates;
  const RobotSubgraph* holder = nullptr;
  for (const auto& sub : data.team.robots) {
    if (gone.count(sub.robot)) continue;
    if (!holder || sub.robot < holder->robot) holder = &sub;
    const auto text = ReadFileToString(out_dir(sub.robot) + "/status.json");
    auto estimate = ReadG2o(out_dir(sub.robot) + "/estimate.g2o");
    EXPECT_TRUE(text.ok() && estimate.ok()) << "robot " << sub.robot << "'s status or estimate";
    if (!text.ok() || !estimate.ok()) return 1.0;
    const nlohmann::json status = nlohmann::json::parse(*text);
    for (const auto& row : status["held_poses"]) {
      const auto& t = row["t"];
      const auto& q = row["q"];
      held[MakeKey(row["robot"].get<RobotId>(), row["index"].get<std::uint64_t>())] =
          Pose3(Eigen::Quaterniond(q[0], q[1], q[2], q[3]), Eigen::Vector3d(t[0], t[1], t[2]));
    }
    for (const auto& [key, pose] : estimate->graph.poses()) estimates[key] = pose;
  }
  auto graph = consensus::SurvivorsGraph(data.team.robots, gone, held);
  EXPECT_TRUE(graph.ok()) << graph.status().ToString();
  if (!graph.ok() || !holder) return 1.0;
  for (const auto& [key, pose] : estimates) EXPECT_TRUE(graph->SetPose(key, pose).ok());
  if (!held.empty()) {
    EXPECT_TRUE(graph->SetFixed(holder->inner.poses().begin()->first).ok());
  }
  const double at_estimates = GraphChi2(*graph);
  PoseGraph central = *graph;
  const SolverSummary solved = SolvePoseGraph(SolverOptions{}, &central);
  EXPECT_TRUE(solved.ok()) << solved.message;
  return (at_estimates - solved.final_chi2) / solved.final_chi2;
}

class PeerTeam {
 public:
  // `name` names the test's directory; `extra_yaml` is appended to every
  // robot's config (e.g. a consensus section), `extra_dds` to its dds
  // section (e.g. ", max_instances_per_neighbour: 300").
  PeerTeam(const std::string& name, int domain, const TeamData& data, std::string extra_yaml = "",
           std::string extra_dds = "")
      : dir_(BinaryDir() / "test_peers" / name), domain_(domain), data_(data) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    for (const auto& sub : data_.team.robots) {
      const std::string config = (dir_ / fmt::format("robot{}.yaml", sub.robot)).string();
      (void)WriteFileAtomically(config, fmt::format(
          "robot: {{id: {0}, name: robot{0}}}\n"
          "dds: {{domain_id: {1}, loopback_only: true{5}}}\n"
          "data: {{g2o_folder: {2}}}\n"
          "loop: {{startup_wait_s: 5.0, status_interval_s: 0.02, persist_interval_s: 0.05}}\n"
          "output: {{dir: {3}}}\n{4}",
          sub.robot, domain, data_.folder, OutDir(sub.robot), extra_yaml, extra_dds));
    }
  }
  ~PeerTeam() {
    for (auto& [robot, p] : processes_) p.Stop(5.0);
  }

  std::string OutDir(RobotId robot) const { return (dir_ / fmt::format("robot{}", robot)).string(); }

  // `extra`: more cmap-peer arguments (--data, --fresh, ...).
  bool Start(RobotId robot, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv = {
        (BinaryDir() / "bin" / "cmap-peer").string(), "--config",
        (dir_ / fmt::format("robot{}.yaml", robot)).string()};
    argv.insert(argv.end(), extra.begin(), extra.end());
    std::filesystem::create_directories(OutDir(robot));
    auto child = ChildProcess::Spawn(argv, OutDir(robot) + "/peer.log");
    if (!child.ok()) return false;
    processes_.erase(robot);
    processes_.emplace(robot, std::move(*child));
    return true;
  }
  void StartAll() {
    for (const auto& sub : data_.team.robots) Start(sub.robot);
  }
  ChildProcess& Process(RobotId robot) { return processes_.at(robot); }
  // SIGTERM then SIGKILL; the exit status (0 for a clean stop).
  int Stop(RobotId robot) { return processes_.at(robot).Stop(10.0); }

  // The current process's status.json, or null until it wrote one.
  nlohmann::json Status(RobotId robot) {
    auto text = ReadFileToString(OutDir(robot) + "/status.json");
    if (!text.ok()) return nullptr;
    nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);
    const auto it = processes_.find(robot);
    if (j.is_discarded() || it == processes_.end() || j.value("pid", 0L) != it->second.pid()) {
      return nullptr;
    }
    return j;
  }

  // True when each of `robots` has finished the same round, CONVERGED or
  // PEER_LOST, seeing exactly `robots` live.
  bool Converged(const std::vector<RobotId>& robots) {
    std::optional<unsigned> round;
    for (RobotId r : robots) {
      const nlohmann::json j = Status(r);
      if (j.is_null() || !j.value("done", false)) return false;
      const std::string t = j.value("termination", "");
      if (t != "CONVERGED" && t != "PEER_LOST") return false;
      if (j.value("live_robots", std::vector<RobotId>{}) != robots) return false;
      if (round && *round != j.value("round", 0u)) return false;
      round = j.value("round", 0u);
    }
    return true;
  }

  // The team's result from the peers' estimate files (all robots).
  SwarmResult Evaluate() {
    std::vector<PeerOutcome> outcomes;
    for (const auto& sub : data_.team.robots) {
      outcomes.push_back({fmt::format("robot{}", sub.robot), sub.robot, OutDir(sub.robot), 0});
    }
    SwarmResult result;
    const cmap::Status s = EvaluateSwarm(data_, outcomes, &result);
    if (!s.ok()) result.message = s.ToString();
    return result;
  }

 private:
  std::filesystem::path dir_;
  int domain_;
  const TeamData& data_;
  std::map<RobotId, ChildProcess> processes_;
};

}  // namespace cmap::peers::testing

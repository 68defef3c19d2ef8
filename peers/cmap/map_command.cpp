// `cmap map`: the whole offline pipeline of a team in one process, on the
// in-process bus: each robot's front end over its recording, a consensus
// round on odometry, loop closures and detections, landmark summaries at
// that estimate, matching against the other robots' landmarks, and a second
// round with the new separators. The same steps the peers take over DDS,
// deterministic, for tuning and for the team benchmark.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "cmap/commands.h"
#include "consensus/team.h"
#include "evaluation/team_accuracy.h"
#include "graph/chi2.h"
#include "graph/pose_graph_solver.h"
#include "io/dataset.h"
#include "mapping/front_end_yaml.h"
#include "peers/peer/peer_config.h"
#include "peers/peer/peer_outputs.h"

namespace cmap::cli {
namespace {

struct MapArgs {
  std::string data;
  std::string peer_config_dir = "configs/peers";  // <dir>/<robot name>.yaml, as cmap swarm
  std::string mode;  // empty: the peer configs' consensus.mode
  int threads = 2;
  bool json = false;
};

struct RobotRun {
  std::unique_ptr<mapping::RobotFrontEnd> front_end;
  Status status = Status::Ok();
};

// Every separator goes to both of its robots (over DDS, the topic does this).
std::vector<RobotSubgraph> Distribute(const std::vector<RobotRun>& runs,
                                      const std::vector<PoseConstraint>& extra) {
  std::vector<RobotSubgraph> team;
  for (const auto& r : runs) {
    RobotSubgraph s = r.front_end->subgraph();
    s.separators.clear();
    team.push_back(std::move(s));
  }
  auto add = [&](const PoseConstraint& c) {
    for (auto& s : team) {
      if (s.inner.HasPose(c.from) || s.inner.HasPose(c.to)) s.separators.push_back(c);
    }
  };
  for (const auto& r : runs) {
    for (const auto& c : r.front_end->subgraph().separators) add(c);
  }
  for (const auto& c : extra) add(c);
  // A separator to a vertex no robot has (a detection stamp past the
  // target's recording) cannot be used by anyone.
  for (auto& s : team) {
    std::erase_if(s.separators, [&](const PoseConstraint& c) {
      return std::none_of(team.begin(), team.end(), [&](const RobotSubgraph& o) {
        return o.robot != s.robot && (o.inner.HasPose(c.from) || o.inner.HasPose(c.to));
      });
    });
  }
  return team;
}

// Ground truth T_world_body at a vertex (evaluation only), or nullopt.
std::optional<Pose3> TruthAt(const Dataset& dataset, Key key, double period_s) {
  const auto robot = KeyRobot(key);
  for (const RobotDataset& r : dataset.robots) {
    if (!robot || r.id != *robot) continue;
    const int i = PoseIndexAtStamp(r.groundtruth, static_cast<double>(KeyIndex(key)) * period_s);
    if (i >= 0) return r.groundtruth[static_cast<std::size_t>(i)].T_world_body;
  }
  return std::nullopt;
}

// How far constraints are from the truth: what a user checks first when a
// second round makes things worse. Per kind: count, median and worst
// translation error (m), median rotation error (deg).
nlohmann::json ConstraintErrors(const Dataset& dataset, const std::vector<PoseConstraint>& constraints,
                                double period_s) {
  std::vector<double> t, r;
  for (const auto& c : constraints) {
    const auto a = TruthAt(dataset, c.from, period_s), b = TruthAt(dataset, c.to, period_s);
    if (!a || !b) continue;
    const Pose3 truth = a->Inverse() * *b;
    t.push_back(TranslationDistance(c.T_from_to, truth));
    r.push_back(RotationAngle(c.T_from_to, truth) * 180.0 / M_PI);
  }
  if (t.empty()) return {{"count", 0}};
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  return {{"count", t.size()},
          {"median_translation_error_m", median(t)},
          {"max_translation_error_m", *std::max_element(t.begin(), t.end())},
          {"median_rotation_error_deg", median(r)}};
}

nlohmann::json AccuracyJson(const TeamAccuracy& a) {
  nlohmann::json robots = nlohmann::json::array();
  for (const auto& r : a.robots) {
    robots.push_back({{"name", r.name},
                      {"poses", r.poses},
                      {"distance_m", r.distance_m},
                      {"ate_odometry_m", r.ate_odometry_m},
                      {"ate_m", r.ate_m ? nlohmann::json(*r.ate_m) : nlohmann::json(nullptr)},
                      {"ate_ratio", r.ate_m && r.ate_odometry_m > 0 ? nlohmann::json(*r.ate_m / r.ate_odometry_m)
                                                                    : nlohmann::json(nullptr)},
                      {"drift_odometry_percent", r.drift_odometry_percent}});
  }
  return robots;
}

int RunMap(const MapArgs& args) {
  auto dataset = ReadDataset(args.data);
  if (!dataset.ok()) {
    std::cerr << "cmap map: " << dataset.status().message() << "\n";
    return 1;
  }
  std::vector<RobotRun> runs(dataset->robots.size());
  double period = 1.0;
  consensus::TeamOptions team_options;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& robot = dataset->robots[i];
    const std::string path = (std::filesystem::path(args.peer_config_dir) / (robot.name + ".yaml")).string();
    auto config = peers::LoadPeerConfig(path);
    if (!config.ok()) {
      std::cerr << "cmap map: " << config.status().message() << "\n";
      return 1;
    }
    period = config->front_end.keyframe_period_s;
    if (i == 0) team_options.agent = config->consensus;
    auto fe = mapping::RobotFrontEnd::Create(*dataset, robot.name, config->front_end);
    if (!fe.ok()) {
      std::cerr << "cmap map: " << fe.status().message() << "\n";
      return 1;
    }
    runs[i].front_end = std::move(*fe);
  }
  // Front ends are independent: one thread per robot, at most args.threads at once.
  for (std::size_t first = 0; first < runs.size(); first += static_cast<std::size_t>(args.threads)) {
    std::vector<std::thread> threads;
    for (std::size_t i = first; i < std::min(runs.size(), first + static_cast<std::size_t>(args.threads)); ++i) {
      threads.emplace_back([&runs, i] { runs[i].status = runs[i].front_end->ProcessRecording(); });
    }
    for (auto& t : threads) t.join();
  }
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!runs[i].status.ok()) {
      std::cerr << "cmap map: " << dataset->robots[i].name << ": " << runs[i].status.message() << "\n";
      return 1;
    }
  }

  if (!args.mode.empty()) team_options.agent.mode = args.mode == "dgs" ? consensus::Mode::kDgs : consensus::Mode::kFull;
  auto round1 = consensus::RunTeam(Distribute(runs, {}), team_options);
  if (!round1.ok()) {
    std::cerr << "cmap map: round 1: " << round1.status().message() << "\n";
    return 1;
  }
  const std::map<Key, Pose3> estimate1 = round1->estimate.poses();

  // Step 5: summaries at the round-1 estimate, exchanged, then matching.
  for (std::size_t i = 0; i < runs.size(); ++i) {
    for (const auto& summary : runs[i].front_end->Summaries(estimate1)) {
      for (std::size_t j = 0; j < runs.size(); ++j) {
        if (j != i) (void)runs[j].front_end->AddSummary(summary);
      }
    }
  }
  std::vector<PoseConstraint> matched;
  for (auto& r : runs) {
    for (int k = 0; k < r.front_end->num_keyframes(); ++k) {
      if (auto c = r.front_end->MatchAgainstTeam(k, estimate1)) matched.push_back(*c);
    }
  }
  std::vector<RobotSubgraph> team2 = Distribute(runs, matched);
  for (auto& s : team2) {
    for (const auto& [key, pose] : s.inner.poses()) {
      if (estimate1.count(key)) (void)s.inner.SetPose(key, estimate1.at(key));
    }
  }
  auto round2 = consensus::RunTeam(team2, team_options);
  if (!round2.ok()) {
    std::cerr << "cmap map: round 2: " << round2.status().message() << "\n";
    return 1;
  }
  // The same final graph solved in one place: the optimum the team should reach.
  auto merged = consensus::MergeTeam(team2);
  if (!merged.ok()) {
    std::cerr << "cmap map: " << merged.status().message() << "\n";
    return 1;
  }
  PoseGraph central = *merged;
  // The reference the distributed rounds are compared with: the tight default.
  const SolverSummary central_summary = SolvePoseGraph(SolverOptions{}, &central);
  auto acc_central = EvaluateTeam(*dataset, central.poses(), period);
  auto acc1 = EvaluateTeam(*dataset, estimate1, period);
  auto acc2 = EvaluateTeam(*dataset, round2->estimate.poses(), period);
  if (!acc1.ok() || !acc2.ok()) {
    std::cerr << "cmap map: evaluation: " << (acc1.ok() ? acc2 : acc1).status().message() << "\n";
    return 1;
  }
  nlohmann::json stats = nlohmann::json::array();
  for (const auto& r : runs) {
    nlohmann::json s = peers::FrontEndStatsJson(r.front_end->stats());
    s["robot"] = r.front_end->robot();
    // The front end's own dead reckoning (wheels, or wheels and scans fused):
    // what the team's information adds is measured against this.
    for (const RobotDataset& data : dataset->robots) {
      if (data.id != r.front_end->robot()) continue;
      if (auto ate = DeadReckoningAte(data, r.front_end->subgraph().inner.poses(), period); ate.ok()) {
        s["ate_dead_reckoning_m"] = *ate;
      }
    }
    stats.push_back(std::move(s));
  }
  auto agents = [](const consensus::TeamResult& t) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& s : t.agents) {
      a.push_back({{"termination", consensus::TerminationName(s.termination)}, {"message", s.message},
                   {"sweeps", {s.sweeps_rotation, s.sweeps_pose, s.sweeps_refine}}});
    }
    return a;
  };
  std::vector<PoseConstraint> loops, detections;
  for (const auto& r : runs) {
    for (const auto& c : r.front_end->subgraph().inner.constraints()) {
      if (c.kind == ConstraintKind::kLoopClosure) loops.push_back(c);
    }
    const auto& seps = r.front_end->subgraph().separators;
    detections.insert(detections.end(), seps.begin(), seps.end());
  }
  nlohmann::json j = {{"dataset", dataset->name},
                      {"constraint_errors", {{"loop_closures", ConstraintErrors(*dataset, loops, period)},
                                             {"detections", ConstraintErrors(*dataset, detections, period)},
                                             {"team_matches", ConstraintErrors(*dataset, matched, period)}}},
                      {"agents_round1", agents(*round1)},
                      {"agents_round2", agents(*round2)},
                      {"mode", team_options.agent.mode == consensus::Mode::kDgs ? "dgs" : "full"},
                      {"front_end", stats},
                      {"round1", {{"converged", round1->converged},
                                  {"chi2", GraphChi2(round1->estimate)},
                                  {"robots", AccuracyJson(*acc1)}}},
                      {"round2", {{"converged", round2->converged},
                                  {"chi2", GraphChi2(round2->estimate)},
                                  {"separators_matched", matched.size()},
                                  {"robots", AccuracyJson(*acc2)}}},
                      {"centralised", {{"chi2", central_summary.final_chi2},
                                       {"robots", acc_central.ok() ? AccuracyJson(*acc_central) : nlohmann::json()}}}};
  if (args.json) {
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << j.dump(2) << "\n";
  return 0;
}

}  // namespace

void RegisterMapCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<MapArgs>();
  CLI::App* cmd = app.add_subcommand("map", "Offline team mapping in one process (front ends + consensus)");
  cmd->add_option("--data", args->data, "dataset directory (cmap sim output)")->required();
  cmd->add_option("--peer-configs", args->peer_config_dir,
                  "folder of <robot>.yaml peer configs (front end and consensus), as cmap swarm uses");
  cmd->add_option("--mode", args->mode, "dgs | full (default: the peer configs')")->check(CLI::IsMember({"dgs", "full"}));
  cmd->add_option("--threads", args->threads, "front ends run at once")->check(CLI::PositiveNumber);
  cmd->add_flag("--json", args->json, "one JSON object");
  cmd->callback([args, &exit_code] { exit_code = RunMap(*args); });
}

}  // namespace cmap::cli

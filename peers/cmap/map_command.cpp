// `cmap map`: the whole pipeline of a team in one process, on the
// in-process bus, deterministic, for tuning and for the team benchmark.
// Offline (the peers' mode over DDS): each robot's front end over its whole
// recording, a consensus round on odometry, loop closures and detections,
// landmark summaries at that estimate, matching against the other robots'
// landmarks, and a second round with the new separators. Online (--online
// EPOCH): the same steps every EPOCH seconds of recording, each front end
// going on from the latest estimate (the seed paper's second approach).
// Then the team map from every robot's keyframe chunks, at ground-truth,
// odometry and the final poses, scored when the dataset has the ground
// truth (team_map.h); --out DIR writes the optimised map into DIR/map/,
// each robot's final estimate into DIR/<robot>/estimate.tum and
// DIR/summary.json for `cmap report --run DIR` (report/run_summary.h).
#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <set>
#include <nlohmann/json.hpp>
#include <thread>
#include <utility>

#include "cmap/commands.h"
#include "cmap/team_map.h"
#include "common/clock.h"
#include "consensus/team.h"
#include "evaluation/team_accuracy.h"
#include "graph/chi2.h"
#include "graph/pose_graph_solver.h"
#include "io/dataset.h"
#include "io/trajectory_interpolation.h"
#include "mapping/front_end_yaml.h"
#include "peers/peer/peer_config.h"
#include "peers/peer/peer_outputs.h"
#include "report/run_summary.h"

namespace cmap::cli {
namespace {

struct MapArgs {
  std::string data;
  std::string peer_config_dir = "configs/peers";  // <dir>/<robot name>.yaml, as cmap swarm
  std::string mode;  // empty: the peer configs' consensus.mode
  int threads = 2;
  double online_epoch_s = 0.0;  // 0: offline
  bool json = false;
  std::string out;  // empty: no map files
  bool map = true;  // build and score the team map
};

struct RobotRun {
  std::unique_ptr<mapping::RobotFrontEnd> front_end;
  Status status = Status::Ok();
};

// Every separator goes to both of its robots (over DDS, the topic does this);
// poses start at `estimate` where it has them.
std::vector<RobotSubgraph> Distribute(const std::vector<RobotRun>& runs, const std::vector<PoseConstraint>& extra,
                                      const std::map<Key, Pose3>& estimate) {
  std::vector<RobotSubgraph> team;
  for (const auto& r : runs) {
    RobotSubgraph s = r.front_end->subgraph();
    s.separators.clear();
    for (const auto& [key, pose] : s.inner.poses()) {
      if (const auto it = estimate.find(key); it != estimate.end()) (void)s.inner.SetPose(key, it->second);
    }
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
std::optional<Pose3> TruthAt(const Dataset& dataset, Key key, const KeyStamps& stamps) {
  const auto robot = KeyRobot(key);
  const auto stamp = stamps.find(key);
  if (stamp == stamps.end()) return std::nullopt;
  for (const RobotDataset& r : dataset.robots) {
    if (!robot || r.id != *robot) continue;
    if (auto pose = PoseAt(r.groundtruth, stamp->second, kEvaluationMaxGap_s); pose.ok()) return *pose;
  }
  return std::nullopt;
}

// Every robot's vertex stamps.
KeyStamps TeamStamps(const std::vector<RobotRun>& runs) {
  KeyStamps stamps;
  for (const RobotRun& r : runs) {
    const auto own = r.front_end->VertexStamps();
    stamps.insert(own.begin(), own.end());
  }
  return stamps;
}

// Step 4 across the team: every sighting made since the last call to its
// target, which completes it into a separator of its own; those near
// vertices the target has not processed yet wait in `pending`.
void DeliverSightings(std::vector<RobotRun>& runs, std::vector<std::size_t>* sent,
                      std::vector<mapping::Sighting>* pending) {
  std::vector<mapping::Sighting> todo = std::exchange(*pending, {});
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& all = runs[i].front_end->sightings();
    for (; (*sent)[i] < all.size(); ++(*sent)[i]) todo.push_back(all[(*sent)[i]]);
  }
  for (const mapping::Sighting& s : todo) {
    for (RobotRun& r : runs) {
      if (r.front_end->robot() != s.target) continue;
      auto c = r.front_end->ResolveSighting(s);
      if (!c.ok() && c.status().code() == StatusCode::kFailedPrecondition) pending->push_back(s);
    }
  }
}

// How far constraints are from the truth: what a user checks first when a
// second round makes things worse. Per kind: count, median and worst
// translation error (m), median rotation error (deg).
nlohmann::json ConstraintErrors(const Dataset& dataset, const std::vector<PoseConstraint>& constraints,
                                const KeyStamps& stamps) {
  std::vector<double> t, r;
  for (const auto& c : constraints) {
    const auto a = TruthAt(dataset, c.from, stamps), b = TruthAt(dataset, c.to, stamps);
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

nlohmann::json OrNull(const std::optional<double>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

// Field names as `cmap swarm --json` gives them per robot.
nlohmann::json AccuracyJson(const TeamAccuracy& a) {
  nlohmann::json robots = nlohmann::json::array();
  for (const auto& r : a.robots) {
    robots.push_back({{"name", r.name},
                      {"poses", r.poses},
                      {"distance_m", r.distance_m},
                      {"ate_odometry_m", r.ate_odometry_m},
                      {"ate_odometry_aligned_m", OrNull(r.ate_odometry_aligned_m)},
                      {"ate_m", OrNull(r.ate_m)},
                      {"ate_ratio", OrNull(r.ate_ratio)},
                      {"ate_ratio_aligned", OrNull(r.ate_ratio_aligned)},
                      {"drift_odometry_percent", r.drift_odometry_percent}});
  }
  return robots;
}

// Steps 1-4 of every front end up to until_s, one thread per robot, at
// most `threads` at once. The first failure, naming the robot.
Status ProcessFrontEnds(std::vector<RobotRun>& runs, const Dataset& dataset, double until_s,
                        const std::map<Key, Pose3>& estimate, int threads) {
  for (std::size_t first = 0; first < runs.size(); first += static_cast<std::size_t>(threads)) {
    std::vector<std::thread> pool;
    for (std::size_t i = first; i < std::min(runs.size(), first + static_cast<std::size_t>(threads)); ++i) {
      pool.emplace_back([&runs, &estimate, until_s, i] {
        runs[i].status = runs[i].front_end->ProcessUntil(until_s, estimate);
      });
    }
    for (auto& t : pool) t.join();
  }
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!runs[i].status.ok()) return Status(runs[i].status.code(), dataset.robots[i].name + ": " + runs[i].status.message());
  }
  return Status::Ok();
}

// Step 5: every robot's summaries at `estimate` to every other robot, then
// each keyframe not matched before (from matched_keyframes[i] on) against them.
std::vector<PoseConstraint> ExchangeAndMatch(std::vector<RobotRun>& runs, const std::map<Key, Pose3>& estimate,
                                             std::vector<int>* matched_keyframes) {
  for (std::size_t i = 0; i < runs.size(); ++i) {
    for (const auto& summary : runs[i].front_end->Summaries(estimate)) {
      for (std::size_t j = 0; j < runs.size(); ++j) {
        if (j != i) (void)runs[j].front_end->AddSummary(summary);
      }
    }
  }
  std::vector<PoseConstraint> matched;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    int& k = (*matched_keyframes)[i];
    for (; k < runs[i].front_end->num_keyframes(); ++k) {
      if (auto c = runs[i].front_end->MatchAgainstTeam(k, estimate)) matched.push_back(*c);
    }
  }
  return matched;
}

nlohmann::json AgentsJson(const consensus::TeamResult& t) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& s : t.agents) {
    a.push_back({{"termination", consensus::TerminationName(s.termination)}, {"message", s.message},
                 {"sweeps", {s.sweeps_rotation, s.sweeps_pose, s.sweeps_refine}}});
  }
  return a;
}

struct MapRound {
  double until_s = 0.0;  // recording time the front ends had reached
  consensus::TeamResult result;
  std::size_t separators_matched = 0;  // team matches in its graph
  double seconds = 0.0;                // wall time of the consensus round
};

// The team map at the final estimate, of the robots connected to the team,
// aligned onto the world as the ATE is.
StatusOr<nlohmann::json> TeamMapJson(const MapArgs& args, const Dataset& dataset,
                                     const std::map<Key, Pose3>& estimate, const KeyStamps& stamps,
                                     double period, const peers::PeerMapOptions& map_options,
                                     const std::set<RobotId>& connected) {
  auto accuracy = EvaluateTeam(dataset, estimate, stamps, connected);
  const bool scored = HasGroundTruth(dataset);
  if (scored && !accuracy.ok()) return accuracy.status();
  TeamMapRequest request;
  request.dataset = &dataset;
  request.data_dir = args.data;
  request.stamps = stamps;
  request.chunk_window_s = period;
  request.estimate = estimate;
  request.scored = scored;
  request.T_world_team = scored ? accuracy->T_world_team : Pose3();
  request.robots = connected;
  request.voxel_size_m = map_options.voxel_size_m;
  request.scan_stride = map_options.scan_stride;
  request.elevation_cell_size_m = map_options.elevation_cell_size_m;
  request.out_dir = args.out;
  request.threads = args.threads;
  return BuildTeamMap(request);
}

// DIR/<robot>/estimate.tum (T_team_body at the vertices' stamps, as a peer
// writes it) and DIR/summary.json. Nothing is sent in one process, so no
// bytes; a robot with separators is in the team's frame.
Status WriteRunFiles(const MapArgs& args, const Dataset& dataset, const std::map<Key, Pose3>& estimate,
                     const KeyStamps& stamps, double period, const std::vector<RobotSubgraph>& team,
                     const std::vector<RobotRun>& runs) {
  report::RunSummary summary{"map", std::filesystem::absolute(args.data).lexically_normal().string(), {}};
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RobotDataset& robot = dataset.robots[i];
    Trajectory trajectory;
    for (const auto& [key, pose] : estimate) {
      const auto stamp = stamps.find(key);
      if (KeyRobot(key) == robot.id && stamp != stamps.end()) trajectory.push_back({stamp->second, pose});
    }
    const std::filesystem::path dir = std::filesystem::path(args.out) / robot.name;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) return IoError(fmt::format("cannot create {}: {}", dir.string(), ec.message()));
    CMAP_RETURN_IF_ERROR(WriteTum((dir / "estimate.tum").string(), trajectory));
    const auto& inner = runs[i].front_end->subgraph().inner.constraints();
    const int loops = static_cast<int>(std::count_if(inner.begin(), inner.end(), [](const PoseConstraint& c) {
      return c.kind == ConstraintKind::kLoopClosure;
    }));
    const int separators = static_cast<int>(team[i].separators.size());
    summary.robots.push_back({robot.name, robot.id, robot.name + "/estimate.tum", period, separators > 0,
                              separators, loops, std::nullopt});
  }
  return report::WriteRunSummary((std::filesystem::path(args.out) / "summary.json").string(), summary);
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
  peers::PeerMapOptions map_options;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const auto& robot = dataset->robots[i];
    const std::string path = (std::filesystem::path(args.peer_config_dir) / (robot.name + ".yaml")).string();
    auto config = peers::LoadPeerConfig(path);
    if (!config.ok()) {
      std::cerr << "cmap map: " << config.status().message() << "\n";
      return 1;
    }
    period = config->front_end.keyframe_period_s;
    if (i == 0) {
      team_options.agent = config->consensus;
      map_options = config->map;
    }
    auto fe = mapping::RobotFrontEnd::Create(*dataset, robot.name, config->front_end);
    if (!fe.ok()) {
      std::cerr << "cmap map: " << fe.status().message() << "\n";
      return 1;
    }
    runs[i].front_end = std::move(*fe);
  }
  if (!args.mode.empty()) team_options.agent.mode = args.mode == "dgs" ? consensus::Mode::kDgs : consensus::Mode::kFull;

  // A round on the graph so far, started from the latest estimate.
  std::map<Key, Pose3> estimate;
  std::vector<PoseConstraint> matched;
  std::vector<MapRound> rounds;
  auto run_round = [&](double until_s) -> Status {
    std::vector<RobotSubgraph> team = Distribute(runs, matched, estimate);
    const double t0 = SteadySeconds();
    auto result = consensus::RunTeam(team, team_options);
    if (!result.ok()) return Status(result.status().code(), fmt::format("round {}: {}", rounds.size() + 1, result.status().message()));
    estimate = result->estimate.poses();
    rounds.push_back({until_s, std::move(*result), matched.size(), SteadySeconds() - t0});
    return Status::Ok();
  };
  const bool online = args.online_epoch_s > 0;
  std::vector<int> matched_keyframes(runs.size(), 0);
  std::vector<std::size_t> sightings_sent(runs.size(), 0);
  std::vector<mapping::Sighting> sightings_pending;
  double front_end_seconds = 0.0;
  for (double until_s = online ? args.online_epoch_s : std::numeric_limits<double>::infinity();;
       until_s += args.online_epoch_s) {
    const double t0 = SteadySeconds();
    Status st = ProcessFrontEnds(runs, *dataset, until_s, estimate, args.threads);
    if (st.ok()) DeliverSightings(runs, &sightings_sent, &sightings_pending);
    front_end_seconds += SteadySeconds() - t0;
    if (st.ok()) st = run_round(until_s);
    if (!st.ok()) {
      std::cerr << "cmap map: " << st.message() << "\n";
      return 1;
    }
    const std::vector<PoseConstraint> found = ExchangeAndMatch(runs, estimate, &matched_keyframes);
    matched.insert(matched.end(), found.begin(), found.end());
    const bool done = std::all_of(runs.begin(), runs.end(), [](const RobotRun& r) { return r.front_end->done(); });
    if (!done) continue;
    // The last matches still need a round (offline: round 2).
    if (!found.empty() || rounds.size() == 1) st = run_round(until_s);
    if (!st.ok()) {
      std::cerr << "cmap map: " << st.message() << "\n";
      return 1;
    }
    break;
  }
  std::vector<RobotSubgraph> team2 = Distribute(runs, matched, estimate);
  // The same final graph solved in one place: the optimum the team should reach.
  auto merged = consensus::MergeTeam(team2);
  if (!merged.ok()) {
    std::cerr << "cmap map: " << merged.status().message() << "\n";
    return 1;
  }
  PoseGraph central = *merged;
  // The reference the distributed rounds are compared with: the tight default.
  const SolverSummary central_summary = SolvePoseGraph(SolverOptions{}, &central);
  // A robot without separators sits in a frame of its own; aligning it with
  // the team would spoil everyone's ATE (as cmap swarm leaves it out too).
  std::set<RobotId> connected;
  for (const RobotSubgraph& sub : team2)
    if (!sub.separators.empty()) connected.insert(sub.robot);
  const KeyStamps stamps = TeamStamps(runs);
  auto acc_central = EvaluateTeam(*dataset, central.poses(), stamps, connected);
  nlohmann::json rounds_json = nlohmann::json::array();
  for (const MapRound& r : rounds) {
    auto accuracy = EvaluateTeam(*dataset, r.result.estimate.poses(), stamps, connected);
    if (!accuracy.ok() && !HasGroundTruth(*dataset)) {
      rounds_json.push_back({{"until_s", std::isfinite(r.until_s) ? nlohmann::json(r.until_s) : nlohmann::json("end")},
                             {"converged", r.result.converged},
                             {"chi2", GraphChi2(r.result.estimate)},
                             {"robots", "not scored: the recording has no ground truth"}});
      continue;
    }
    if (!accuracy.ok()) {
      std::cerr << "cmap map: evaluation: " << accuracy.status().message() << "\n";
      return 1;
    }
    rounds_json.push_back({{"until_s", std::isfinite(r.until_s) ? nlohmann::json(r.until_s) : nlohmann::json("end")},
                           {"converged", r.result.converged},
                           {"chi2", GraphChi2(r.result.estimate)},
                           {"separators_matched", r.separators_matched},
                           {"seconds", r.seconds},
                           {"agents", AgentsJson(r.result)},
                           {"robots", AccuracyJson(*accuracy)}});
  }
  nlohmann::json stats = nlohmann::json::array();
  for (const auto& r : runs) {
    nlohmann::json s = peers::FrontEndStatsJson(r.front_end->stats());
    s["robot"] = r.front_end->robot();
    // The front end's own dead reckoning (wheels, or wheels and scans fused):
    // what the team's information adds is measured against this.
    for (const RobotDataset& data : dataset->robots) {
      if (data.id != r.front_end->robot()) continue;
      if (auto ate = DeadReckoningAte(data, r.front_end->subgraph().inner.poses(), stamps); ate.ok()) {
        s["ate_dead_reckoning_m"] = *ate;
      }
    }
    stats.push_back(std::move(s));
  }
  std::vector<PoseConstraint> loops, detections;
  for (const auto& r : runs) {
    for (const auto& c : r.front_end->subgraph().inner.constraints()) {
      if (c.kind == ConstraintKind::kLoopClosure) loops.push_back(c);
    }
    const auto& seps = r.front_end->subgraph().separators;
    detections.insert(detections.end(), seps.begin(), seps.end());
  }
  nlohmann::json j = {{"dataset", dataset->name},
                      {"constraint_errors", {{"loop_closures", ConstraintErrors(*dataset, loops, stamps)},
                                             {"detections", ConstraintErrors(*dataset, detections, stamps)},
                                             {"team_matches", ConstraintErrors(*dataset, matched, stamps)}}},
                      {"mode", team_options.agent.mode == consensus::Mode::kDgs ? "dgs" : "full"},
                      {"online_epoch_s", online ? nlohmann::json(args.online_epoch_s) : nlohmann::json(nullptr)},
                      {"front_end_seconds", front_end_seconds},
                      {"front_end", stats},
                      {"rounds", rounds_json},
                      {"final", rounds_json.back()},
                      {"relative_gap", (GraphChi2(rounds.back().result.estimate) - central_summary.final_chi2) /
                                           central_summary.final_chi2},
                      {"centralised", {{"chi2", central_summary.final_chi2},
                                       {"robots", acc_central.ok() ? AccuracyJson(*acc_central) : nlohmann::json()}}}};
  if (args.map) {
    auto team_map = TeamMapJson(args, *dataset, estimate, stamps, period, map_options, connected);
    if (!team_map.ok()) {
      std::cerr << "cmap map: team map: " << team_map.status().message() << "\n";
      return 1;
    }
    j["map"] = std::move(*team_map);
  }
  if (!args.out.empty()) {
    if (Status st = WriteRunFiles(args, *dataset, estimate, stamps, period, team2, runs); !st.ok()) {
      std::cerr << "cmap map: " << st.message() << "\n";
      return 1;
    }
  }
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
  CLI::App* cmd = app.add_subcommand("map", "Team mapping in one process (front ends + consensus), offline or --online");
  cmd->add_option("--data", args->data, "dataset directory (cmap sim output)")->required();
  cmd->add_option("--peer-configs", args->peer_config_dir,
                  "folder of <robot>.yaml peer configs (front end and consensus), as cmap swarm uses");
  cmd->add_option("--mode", args->mode, "dgs | full (default: the peer configs')")->check(CLI::IsMember({"dgs", "full"}));
  cmd->add_option("--threads", args->threads, "front ends run at once")->check(CLI::PositiveNumber);
  cmd->add_option("--online", args->online_epoch_s,
                  "online mode: match and optimise every this many seconds of recording, each front end going on "
                  "from the latest estimate (default: offline, the whole recording first)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--json", args->json, "one JSON object");
  cmd->add_option("--out", args->out, "write the optimised team map into DIR/map/ (cloud.ply, cloud.pcd, elevation.tif, elevation.png), "
                  "each robot's DIR/<robot>/estimate.tum and DIR/summary.json (for cmap report)");
  cmd->add_flag("!--no-map", args->map, "skip building and scoring the team map");
  cmd->callback([args, &exit_code] { exit_code = RunMap(*args); });
}

}  // namespace cmap::cli

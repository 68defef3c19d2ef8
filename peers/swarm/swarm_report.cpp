#include "peers/swarm/swarm_report.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>
#include <nlohmann/json.hpp>

#include "consensus/team.h"
#include "evaluation/team_accuracy.h"
#include "evaluation/trajectory_metrics.h"
#include "graph/chi2.h"
#include "graph/pose_graph_solver.h"
#include "io/key_stamps.h"
#include "io/trajectory_io.h"
#include "peers/peer/peer_state.h"

namespace cmap::peers {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

StatusOr<RobotReport> ReadPeerReport(const PeerOutcome& peer) {
  const std::string path = (fs::path(peer.out_dir) / "status.json").string();
  auto text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  const json j = json::parse(*text, nullptr, false);
  if (j.is_discarded()) return InvalidArgument(path + ": malformed JSON");
  RobotReport r;
  r.name = peer.name;
  r.robot = peer.robot;
  r.exit_status = peer.exit_status;
  r.poses = j.value("poses", 0);
  r.separators = j.value("separators", 0);
  r.bytes_sent = j.value("bytes_sent", std::uint64_t{0});
  r.termination = j.value("termination", "");
  r.incarnation = j.value("incarnation", 0u);
  r.round = j.value("round", 0u);
  r.samples_rejected = j.value("samples_rejected", std::uint64_t{0});
  r.local_cost = j.value("local_cost", 0.0);
  if (j.contains("front_end")) {
    const json& f = j["front_end"];
    r.separators_found = f.value("detection_separators", 0) + f.value("team_matches", 0);
    r.loop_closures = f.value("loop_closures", 0);
    r.from_recording = true;
    r.sightings = f.value("sightings", 0);
    r.detections_used = f.value("detection_separators", 0);
    r.detections_skipped = f.value("detections_skipped", 0);
    r.detections_skipped_by_reason = f.value("detections_skipped_by_reason", std::map<std::string, int>{});
    r.keyframe_period_s = f.value("keyframe_period_s", 1.0);
  }
  if (j.contains("live")) {
    const json& l = j["live"];
    r.live = true;
    r.scans_used = l.value("clouds_used", std::int64_t{0});
    r.scans_between_keyframes = l.value("clouds_between_keyframes", std::int64_t{0});
    r.scans_dropped = l.value("clouds_dropped", std::int64_t{0});
    r.live_rejected = l.value("rejected", std::int64_t{0});
  }
  const double done_s = j.value("done_s", -1.0);
  if (done_s >= 0.0) r.round_seconds = done_s - j.value("round_started_s", 0.0);
  const json topics = j.value("topics", json::object());  // items() must not outlive it
  for (const auto& [name, t] : topics.items()) {
    r.topics[name] = {t.value("samples_sent", std::uint64_t{0}), t.value("bytes_sent", std::uint64_t{0}),
                      t.value("samples_received", std::uint64_t{0}),
                      t.value("bytes_received", std::uint64_t{0}),
                      t.value("samples_rejected", std::uint64_t{0})};
  }
  auto sent = [&r](const char* topic) {
    const auto it = r.topics.find(topic);
    return it == r.topics.end() ? std::uint64_t{0} : it->second.bytes_sent;
  };
  r.chunk_bytes_sent = sent("cmap/map_chunks");
  r.trajectory_bytes_sent = sent("cmap/map_trajectories");
  return r;
}

// Sets the merged graph's poses of `peer` from its estimate.g2o.
Status ApplyEstimate(const PeerOutcome& peer, PoseGraph* merged) {
  auto estimate = ReadG2o((fs::path(peer.out_dir) / "estimate.g2o").string());
  if (!estimate.ok()) return estimate.status();
  for (const auto& [key, pose] : estimate->graph.poses()) {
    if (!merged->HasPose(key)) {
      return InvalidArgument(fmt::format("{}'s estimate holds unknown vertex {}", peer.name, KeyToString(key)));
    }
    CMAP_RETURN_IF_ERROR(merged->SetPose(key, pose));
  }
  return Status::Ok();
}

// One SE(3) alignment of the whole team to the ground truth, then the
// translation RMSE of each robot's poses.
void FillAte(const std::map<Key, Pose3>& truth, const PoseGraph& merged, std::vector<RobotReport>* robots) {
  Trajectory gt, est;
  std::vector<Key> keys;
  for (const auto& [key, pose] : merged.poses()) {
    const auto it = truth.find(key);
    if (it == truth.end()) continue;
    gt.push_back({static_cast<double>(keys.size()), it->second});
    est.push_back({static_cast<double>(keys.size()), pose});
    keys.push_back(key);
  }
  EvaluationOptions options;
  options.alignment = AlignmentMode::kSE3;
  auto errors = EvaluateTrajectory(gt, est, options);
  if (!errors.ok()) return;
  std::map<RobotId, std::pair<double, int>> sums;
  for (const PoseError& e : errors->poses) {
    const Key key = keys.at(static_cast<std::size_t>(std::lround(e.stamp_s)));
    auto& [sum, n] = sums[KeyRobot(key).value_or(-1)];
    sum += e.translation_error_m.squaredNorm();
    ++n;
  }
  for (RobotReport& r : *robots) {
    const auto it = sums.find(r.robot);
    if (it != sums.end() && it->second.second > 0) r.ate_m = std::sqrt(it->second.first / it->second.second);
  }
}

// A recording's team graph is what the peers built: their persisted subgraphs.
StatusOr<PoseGraph> MergePeerStates(const std::vector<PeerOutcome>& peers) {
  std::vector<RobotSubgraph> team;
  for (const PeerOutcome& peer : peers) {
    auto state = LoadPeerState((fs::path(peer.out_dir) / "state.json").string());
    if (!state.ok()) return state.status();
    team.push_back(std::move(state->problem));
  }
  return consensus::MergeTeam(team);
}

// The seed paper's figures per robot: ATE of dead reckoning and of the team
// estimate, and the distance driven.
void FillRecordingAccuracy(const Dataset& dataset, const PoseGraph& merged, const KeyStamps& stamps,
                           std::vector<RobotReport>* robots) {
  std::set<RobotId> connected;
  for (const RobotReport& r : *robots) {
    if (r.separators > 0) connected.insert(r.robot);
  }
  auto accuracy = EvaluateTeam(dataset, merged.poses(), stamps, connected);
  if (!accuracy.ok()) return;
  for (RobotReport& r : *robots) {
    for (const RobotAccuracy& a : accuracy->robots) {
      if (a.robot != r.robot) continue;
      r.ate_m = a.ate_m;  // none for a robot with no separator: not in the team's frame
      r.ate_odometry_m = a.ate_odometry_m;
      r.ate_odometry_aligned_m = a.ate_odometry_aligned_m;
      r.ate_ratio = a.ate_ratio;
      r.ate_ratio_aligned = a.ate_ratio_aligned;
      r.distance_m = a.distance_m;
      r.drift_odometry_percent = a.drift_odometry_percent;
    }
  }
}

json OrNull(const std::optional<double>& value) { return value ? json(*value) : json(nullptr); }

// A table cell: "-" for a figure that does not exist (e.g. no team ATE for
// a robot without separators), never a 0 that reads as a result.
std::string Fixed(const std::optional<double>& value, int decimals) {
  return value ? fmt::format("{:.{}f}", *value, decimals) : "-";
}
std::string Percent(const std::optional<double>& percent, int decimals) {
  return percent ? fmt::format("{:.{}f}%", *percent, decimals) : "-";
}
std::optional<double> AsPercent(const std::optional<double>& ratio) {
  return ratio ? std::optional<double>(100.0 * *ratio) : std::nullopt;
}

// The recording-only cells of a table row (or of the header).
std::string RecordingColumns(const std::string& distance, const std::string& drift,
                             const std::string& odom, const std::string& odom_aligned,
                             const std::string& ratio, const std::string& ratio_aligned,
                             const std::string& found, const std::string& loops,
                             const std::string& sightings, const std::string& used, const std::string& skipped) {
  return fmt::format(" {:>8} {:>7} {:>8} {:>8} {:>6} {:>9} {:>6} {:>6} {:>6} {:>6} {:>6}", distance, drift, odom,
                     odom_aligned, ratio, ratio_aligned, found, loops, sightings, used, skipped);
}

// The team's detections accounted for: every one sent is used, skipped
// (with why) or still waiting for its target.
std::string DetectionLine(const SwarmResult& r) {
  int sent = 0, used = 0, skipped = 0;
  std::map<std::string, int> reasons;
  for (const RobotReport& x : r.robots) {
    sent += x.sightings;
    used += x.detections_used;
    skipped += x.detections_skipped;
    for (const auto& [why, n] : x.detections_skipped_by_reason) reasons[why] += n;
  }
  std::string out = fmt::format("detections: {} sent as sightings, {} used as separators, {} skipped", sent, used,
                                skipped);
  std::vector<std::string> parts;
  for (const auto& [why, n] : reasons) parts.push_back(fmt::format("{} {}", n, why));
  if (!parts.empty()) out += fmt::format(" ({})", fmt::join(parts, ", "));
  return out + "\n";
}

// Live runs: per robot, what became of the scans its topics brought.
std::string LiveLine(const SwarmResult& r) {
  std::vector<std::string> parts;
  for (const RobotReport& x : r.robots) {
    if (!x.live) continue;
    parts.push_back(fmt::format("{} {} used, {} between keyframes, {} dropped behind, {} refused", x.name,
                                x.scans_used, x.scans_between_keyframes, x.scans_dropped, x.live_rejected));
  }
  return parts.empty() ? "" : fmt::format("live scans: {}\n", fmt::join(parts, "; "));
}

}  // namespace

Status EvaluateSwarm(const TeamData& data, const std::vector<PeerOutcome>& peers, SwarmResult* result) {
  // The graph the team agreed on (its peers' separators, after their
  // outlier test), so the reference optimises the same objective; the
  // data's own graph when a peer left no state.
  auto merged = MergePeerStates(peers);
  if (!merged.ok() && !data.recording) merged = MergeSubgraphs(data.team);
  if (!merged.ok()) return merged.status();
  PoseGraph central = *merged;
  // The reference for relative_gap, so solved to the tight default: the
  // 1e-6 stop of SolverOptions::Centralised() left it above the team's own
  // result on blocks4 (gap -2e-8).
  const SolverSummary solved = SolvePoseGraph(SolverOptions{}, &central);
  if (!solved.ok()) return Internal("centralised solve failed: " + solved.message);
  result->centralised_chi2 = solved.final_chi2;
  double total_cost = 0.0;
  KeyStamps stamps;
  for (const PeerOutcome& peer : peers) {
    auto report = ReadPeerReport(peer);
    if (!report.ok()) return report.status();
    CMAP_RETURN_IF_ERROR(ApplyEstimate(peer, &*merged));
    if (data.recording) {
      auto own = ReadKeyStamps((fs::path(peer.out_dir) / kVertexStampsFile).string());
      if (!own.ok()) return own.status();
      stamps.insert(own->begin(), own->end());
    }
    result->rounds = std::max(result->rounds, report->round);
    result->round_seconds = std::max(result->round_seconds, report->round_seconds);
    total_cost += report->local_cost;
    result->robots.push_back(std::move(*report));
  }
  for (RobotReport& r : result->robots) r.chi2_share = total_cost > 0 ? r.local_cost / total_cost : 0.0;
  result->final_chi2 = GraphChi2(*merged);
  result->relative_gap = (result->final_chi2 - result->centralised_chi2) /
                         std::max(result->centralised_chi2, 1e-300);
  if (!data.ground_truth.empty()) FillAte(data.ground_truth, *merged, &result->robots);
  if (data.recording && !result->robots.empty()) {
    FillRecordingAccuracy(*data.recording, *merged, stamps, &result->robots);
  }
  return Status::Ok();
}

Status CompareInProcess(const TeamData& data, const consensus::AgentOptions& options,
                        SwarmResult* result) {
  if (data.recording) {
    return FailedPrecondition("--compare-in-process needs a g2o team; for a recording, cmap map runs "
                              "the whole pipeline in one process");
  }
  consensus::TeamOptions team;
  team.agent = options;
  const auto start = std::chrono::steady_clock::now();
  auto run = consensus::RunTeam(data.team.robots, team);
  if (!run.ok()) return run.status();
  InProcessComparison c;
  c.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  c.chi2 = GraphChi2(run->estimate);
  c.relative_difference = std::abs(result->final_chi2 - c.chi2) / std::max(c.chi2, 1e-300);
  result->in_process = c;
  return Status::Ok();
}

std::string SwarmResultToJson(const SwarmResult& r) {
  json robots = json::array();
  for (const RobotReport& x : r.robots) {
    json topics = json::object();
    for (const auto& [name, t] : x.topics) {
      topics[name] = {{"bytes_sent", t.bytes_sent}, {"samples_sent", t.samples_sent},
                      {"samples_rejected", t.samples_rejected}};
    }
    robots.push_back({{"name", x.name}, {"robot", x.robot}, {"poses", x.poses},
                      {"separators", x.separators}, {"bytes_sent", x.bytes_sent},
                      {"chunk_bytes_sent", x.chunk_bytes_sent},
                      {"trajectory_bytes_sent", x.trajectory_bytes_sent},
                      {"ate_m", OrNull(x.ate_m)},
                      {"ate_odometry_m", OrNull(x.ate_odometry_m)},
                      {"ate_odometry_aligned_m", OrNull(x.ate_odometry_aligned_m)},
                      {"ate_ratio", OrNull(x.ate_ratio)},
                      {"ate_ratio_aligned", OrNull(x.ate_ratio_aligned)},
                      {"distance_m", OrNull(x.distance_m)},
                      {"drift_odometry_percent", OrNull(x.drift_odometry_percent)},
                      {"separators_found", x.separators_found}, {"loop_closures", x.loop_closures},
                      {"sightings", x.sightings}, {"detections_used", x.detections_used},
                      {"detections_skipped", x.detections_skipped},
                      {"detections_skipped_by_reason", x.detections_skipped_by_reason},
                      {"live", x.live ? json{{"scans_used", x.scans_used},
                                             {"scans_between_keyframes", x.scans_between_keyframes},
                                             {"scans_dropped", x.scans_dropped},
                                             {"rejected", x.live_rejected}}
                                      : json(nullptr)},
                      {"termination", x.termination}, {"incarnation", x.incarnation},
                      {"round", x.round}, {"chi2_share", x.chi2_share},
                      {"samples_rejected", x.samples_rejected}, {"exit_status", x.exit_status},
                      {"topics", topics}});
  }
  json j = {{"scenario", r.scenario}, {"converged", r.converged}, {"seconds", r.seconds},
            {"round_seconds", r.round_seconds},
            {"rounds", r.rounds}, {"final_chi2", r.final_chi2},
            {"centralised_chi2", r.centralised_chi2}, {"relative_gap", r.relative_gap},
            {"robots", robots}};
  if (!r.message.empty()) j["message"] = r.message;
  if (r.in_process) {
    j["in_process"] = {{"chi2", r.in_process->chi2}, {"wall_s", r.in_process->wall_s},
                       {"relative_difference", r.in_process->relative_difference}};
  }
  return j.dump(2) + "\n";
}

std::string SwarmResultToTable(const SwarmResult& r) {
  std::string out = fmt::format("{}: {} after {:.2f} s (last round {:.2f} s), {} rounds\n",
                                r.scenario, r.converged ? "converged" : "NOT converged", r.seconds,
                                r.round_seconds, r.rounds);
  if (!r.message.empty()) out += "  " + r.message + "\n";
  const bool recording = !r.robots.empty() && r.robots.front().from_recording;
  out += fmt::format("{:<10} {:>5} {:>6} {:>10} {:>12} {:>11} {:>10} {:>10} {:>9} {:>11} {:>5} {:>8}",
                     "robot", "poses", "seps", "chi2 share", "bytes sent", "chunk bytes",
                     "traj bytes", "ATE [m]", "rejected", "termination", "inc", "exit");
  if (recording) {
    out += RecordingColumns("dist [m]", "drift", "odom ATE", "odom al.", "ratio", "ratio al.",
                            "found", "loops", "sight", "used", "skip");
  }
  out += "\n";
  for (const RobotReport& x : r.robots) {
    out += fmt::format("{:<10} {:>5} {:>6} {:>10.4f} {:>12} {:>11} {:>10} {:>10} {:>9} {:>11} {:>5} {:>8}",
                       x.name, x.poses, x.separators, x.chi2_share, x.bytes_sent, x.chunk_bytes_sent,
                       x.trajectory_bytes_sent, Fixed(x.ate_m, 4),
                       x.samples_rejected, x.termination, x.incarnation, x.exit_status);
    if (recording) {
      out += RecordingColumns(Fixed(x.distance_m, 1), Percent(x.drift_odometry_percent, 2),
                              Fixed(x.ate_odometry_m, 3), Fixed(x.ate_odometry_aligned_m, 3),
                              Percent(AsPercent(x.ate_ratio), 0),
                              Percent(AsPercent(x.ate_ratio_aligned), 0),
                              std::to_string(x.separators_found), std::to_string(x.loop_closures),
                              std::to_string(x.sightings), std::to_string(x.detections_used),
                              std::to_string(x.detections_skipped));
    }
    out += "\n";
  }
  out += "bytes sent: every DDS topic; chunk bytes, traj bytes: the team map's share (cmap/map_chunks, "
         "cmap/map_trajectories)\n";
  if (recording) {
    out += "odom ATE: dead reckoning from the true start; odom al.: the same, SE(3)-aligned per "
           "robot; ratio: ATE / odom ATE; ratio al.: ATE / odom al.; sight: own detections sent; "
           "used: others' of it made separators; skip: refused\n";
    out += DetectionLine(r);
    out += LiveLine(r);
    if (!r.robots.front().ate_odometry_m) out += "no ground truth: ATE, distance and drift could not be scored\n";
  }
  out += fmt::format("final chi2 {:.10g}, centralised {:.10g}, relative gap {:.3e}\n", r.final_chi2,
                     r.centralised_chi2, r.relative_gap);
  if (r.in_process) {
    out += fmt::format("in-process bus: chi2 {:.10g} in {:.3f} s, relative difference {:.3e}\n",
                       r.in_process->chi2, r.in_process->wall_s, r.in_process->relative_difference);
  }
  return out;
}

}  // namespace cmap::peers

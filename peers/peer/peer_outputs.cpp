#include "peers/peer/peer_outputs.h"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/g2o_io.h"
#include "io/key_stamps.h"
#include "io/trajectory_io.h"

namespace cmap::peers {
namespace {

using nlohmann::json;

json TopicsJson(const std::map<std::string, TopicStats>& topics) {
  json out = json::object();
  for (const auto& [name, t] : topics) {
    out[name] = {{"samples_sent", t.samples_sent},         {"bytes_sent", t.bytes_sent},
                 {"samples_received", t.samples_received}, {"bytes_received", t.bytes_received},
                 {"samples_rejected", t.samples_rejected}};
  }
  return out;
}

// Bytes of the two map topics beside the counts of what the map did.
json LiveJson(const PeerLiveStats& l) {
  return {{"clouds_received", l.clouds_received},
          {"clouds_used", l.clouds_used},
          {"clouds_between_keyframes", l.clouds_between_keyframes},
          {"clouds_dropped", l.clouds_dropped},
          {"odometry", l.odometry},
          {"detections", l.detections},
          {"rejected", l.rejected},
          {"rejected_by_reason", l.rejected_by_reason},
          {"newest_stamp_s", l.newest_stamp_s},
          {"processed_until_s", l.processed_until_s},
          {"behind_s", l.behind_s},
          {"extrinsic_from_tf", l.extrinsic_from_tf},
          {"ended", l.ended}};
}

json MapJson(const PeerMapStats& m, const std::map<std::string, TopicStats>& topics) {
  auto sent = [&topics](const char* topic) {
    const auto it = topics.find(topic);
    return it == topics.end() ? std::uint64_t{0} : it->second.bytes_sent;
  };
  return {{"own_keyframes", m.own_keyframes},
          {"chunks_built", m.chunks_built},
          {"chunk_build_failures", m.chunk_build_failures},
          {"build_cpu_s", m.build_cpu_s},
          {"build_wall_s", m.build_wall_s},
          {"building", m.building()},
          {"chunks_received", m.chunks_received},
          {"chunks_republished", m.chunks_republished},
          {"chunks_pending", m.chunks_pending},
          {"chunks_placed", m.chunks_placed},
          {"trajectories_applied", m.trajectories_applied},
          {"trajectories_stale", m.trajectories_stale},
          {"voxels", m.voxels},
          {"elevation_cells", m.elevation_cells},
          {"writes", m.writes},
          {"write_wall_s", m.write_wall_s},
          {"robots", m.robots_in_map},
          {"rejections", m.rejections},
          {"chunk_bytes_sent", sent("cmap/map_chunks")},
          {"trajectory_bytes_sent", sent("cmap/map_trajectories")}};
}

// A lost neighbour's vertices as this peer's refinement holds them: enough
// for anyone to rebuild the graph the survivors optimised.
json HeldPosesJson(const std::map<Key, Pose3>& held) {
  json rows = json::array();
  for (const auto& [key, pose] : held) {
    const Eigen::Quaterniond& q = pose.rotation;
    rows.push_back(json{{"robot", KeyRobot(key).value_or(-1)},
                        {"index", KeyIndex(key)},
                        {"t", {pose.translation.x(), pose.translation.y(), pose.translation.z()}},
                        {"q", {q.w(), q.x(), q.y(), q.z()}}});
  }
  return rows;
}

json VerdictsJson(const std::vector<outliers::MeasurementVerdict>& verdicts) {
  json out = json::array();
  for (const auto& v : verdicts) {
    out.push_back({{"from", KeyToString(v.measurement.from)},
                   {"to", KeyToString(v.measurement.to)},
                   {"from_key", v.measurement.from},
                   {"to_key", v.measurement.to},
                   {"verdict", outliers::VerdictName(v.verdict)},
                   {"consistent_with", v.consistent_with},
                   {"detail", v.detail}});
  }
  return out;
}

// status.json's "outliers": what the consistency test kept and rejected.
json OutliersJson(const PeerStatusReport& r) {
  json pairs = json::array();
  int rejected = 0;
  for (const auto& p : r.pcm_pairs) {
    rejected += static_cast<int>(p.rejected.size());
    pairs.push_back({{"robots", {p.self, p.other}},
                     {"chain_known", p.chain_known},
                     {"candidates", p.candidates},
                     {"duplicates", p.duplicates},
                     {"kept", p.kept},
                     {"rejected", VerdictsJson(p.rejected)},
                     {"exact", p.exact},
                     {"runs", p.runs}});
  }
  return {{"pcm", r.pcm_enabled},
          {"separators_rejected", rejected},
          {"waiting_for_chains", r.pcm_waiting},
          {"chains_refused", r.chains_refused},
          {"false_team_matches_injected", r.false_team_matches_injected},
          {"pairs", pairs},
          {"loop_closures",
           {{"tested", r.loop_closures.tested},
            {"kept", r.loop_closures.kept},
            {"rejected_after_admission", r.loop_closures.rejected_after_admission},
            {"rejected", VerdictsJson(r.loop_closures.rejected)}}}};
}

}  // namespace

nlohmann::json FrontEndStatsJson(const mapping::FrontEndStats& f) {
  return {{"vertices", f.vertices},
          {"keyframes", f.keyframes},
          {"scans_rejected", f.scans_rejected},
          {"scan_odometry_fused", f.scan_odometry_fused},
          {"scan_odometry_refused", f.scan_odometry_refused},
          {"scan_odometry_cpu_s", f.scan_odometry_cpu_s},
          {"loop_closures", f.loop_closures},
          {"loop_closures_gated", f.loop_closures_gated},
          {"scans_outside_odometry", f.scans_outside_odometry},
          {"sightings", f.sightings},
          {"detection_separators", f.detection_separators},
          {"detections_skipped", f.detections_skipped},
          {"detections_skipped_by_reason", f.detections_skipped_by_reason},
          {"team_matches", f.team_matches},
          {"team_matches_gated", f.team_matches_gated},
          {"summary_bytes", f.summary_bytes},
          {"features_cpu_s", f.features_cpu_s},
          {"matching_cpu_s", f.matching_cpu_s},
          {"match_terminations", f.match_terminations}};
}

PeerPaths MakePeerPaths(const std::string& output_dir) {
  const std::filesystem::path dir(output_dir);
  return {(dir / "estimate.tum").string(), (dir / "estimate.g2o").string(), (dir / kVertexStampsFile).string(),
          (dir / "status.json").string(), (dir / "state.json").string()};
}

Status WriteStatusJson(const std::string& path, const PeerStatusReport& r) {
  const consensus::AgentSummary& s = r.summary;
  json agent_bytes = json::object();
  for (int t = 0; t < consensus::kNumMessageTypes; ++t) {
    agent_bytes[consensus::MessageTypeName(static_cast<consensus::MessageType>(t))] = s.bytes_sent_by_type[static_cast<std::size_t>(t)];
  }
  std::uint64_t dds_bytes = 0;
  for (const auto& [name, t] : r.topics) dds_bytes += t.bytes_sent;
  json j = {
      {"robot", r.robot},
      {"name", r.name},
      {"pid", r.pid},
      {"incarnation", r.incarnation},
      {"recovered", r.recovered},
      {"elapsed_s", r.elapsed_s},
      {"round", s.round},
      {"round_started_s", r.round_started_s},
      {"done_s", r.done_s},
      {"done", s.termination != consensus::Termination::kRunning && !r.busy},
      {"busy", r.busy},
      {"termination", consensus::TerminationName(s.termination)},
      {"message", s.message},
      {"sweeps", {{"rotation", s.sweeps_rotation}, {"pose", s.sweeps_pose}, {"refine", s.sweeps_refine}}},
      {"local_cost", s.local_cost},
      {"live_robots", r.live_robots},
      {"poses", r.poses},
      {"separators", r.separators},
      {"received_separators", r.received_separators},
      {"bytes_sent", dds_bytes},
      {"agent_bytes_sent", s.bytes_sent},
      {"agent_bytes_sent_by_type", agent_bytes},
      {"agent_messages_rejected", s.messages_rejected},
      {"agent_values_ignored", s.values_ignored},
      {"samples_rejected", r.samples_rejected},
      {"rejections_by_reason", r.rejections_by_reason},
      {"caps_hit", r.caps_hit},
      {"topics", TopicsJson(r.topics)}};
  j["held_poses"] = HeldPosesJson(r.held_poses);
  j["outliers"] = OutliersJson(r);
  if (r.map) j["map"] = MapJson(*r.map, r.topics);
  if (r.live) j["live"] = LiveJson(*r.live);
  if (r.front_end) {
    json f = FrontEndStatsJson(*r.front_end);
    f["phase"] = r.front_end_phase;
    f["keyframe_period_s"] = r.keyframe_period_s;
    j["front_end"] = std::move(f);
  }
  return WriteFileAtomically(path, j.dump(2) + "\n");
}

Status WriteEstimate(const PeerPaths& paths, const RobotSubgraph& problem,
                     const std::map<Key, Pose3>& estimate, const std::map<Key, double>& stamps) {
  PoseGraph graph = problem.inner;
  Trajectory trajectory;
  std::map<Key, double> own_stamps;
  for (const auto& [key, pose] : estimate) {
    if (!graph.HasPose(key)) continue;
    CMAP_RETURN_IF_ERROR(graph.SetPose(key, pose));
    const auto stamp = stamps.find(key);
    trajectory.push_back({stamp != stamps.end() ? stamp->second : static_cast<double>(KeyIndex(key)), pose});
    if (stamp != stamps.end()) own_stamps.insert(*stamp);
  }
  std::sort(trajectory.begin(), trajectory.end(),
            [](const StampedPose& a, const StampedPose& b) { return a.stamp_s < b.stamp_s; });
  CMAP_RETURN_IF_ERROR(WriteTum(paths.estimate_tum, trajectory));
  if (!own_stamps.empty()) CMAP_RETURN_IF_ERROR(WriteKeyStamps(paths.vertex_stamps_csv, own_stamps));
  return WriteG2o(paths.estimate_g2o, graph);
}

}  // namespace cmap::peers

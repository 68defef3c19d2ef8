#include "peers/swarm/team_data.h"

#include <fmt/format.h>

#include <filesystem>

#include "consensus/partition.h"
#include "io/trajectory_io.h"

namespace cmap::peers {
namespace {

namespace fs = std::filesystem;

// Robot r's file as ReadMultiRobotFolder expects it: its vertices and inner
// edges, then every separator touching it. FormatG2o writes the edges of a
// throwaway graph holding just the separators and their endpoints.
std::string FormatRobotFile(const RobotSubgraph& sub) {
  std::string text = FormatG2o(sub.inner);
  PoseGraph edges;
  for (const auto& c : sub.separators) {
    for (Key k : {c.from, c.to}) {
      if (!edges.HasPose(k)) (void)edges.AddPose(k, Pose3());
    }
    (void)edges.AddConstraint(c);
  }
  const std::string all = FormatG2o(edges);
  std::size_t pos = 0;
  while (pos < all.size()) {
    const std::size_t end = all.find('\n', pos);
    const std::string line = all.substr(pos, end - pos + 1);
    if (line.rfind("EDGE", 0) == 0) text += line;
    pos = end == std::string::npos ? all.size() : end + 1;
  }
  return text;
}

Status WriteSplit(const std::string& file, int robots, const std::string& folder) {
  auto graph = ReadG2o(file);
  if (!graph.ok()) return graph.status();
  auto split = consensus::SplitContiguous(graph->graph, robots);
  if (!split.ok()) return split.status();
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) return IoError(fmt::format("cannot create {}: {}", folder, ec.message()));
  for (const RobotSubgraph& sub : *split) {
    CMAP_RETURN_IF_ERROR(WriteFileAtomically((fs::path(folder) / fmt::format("{}.g2o", sub.robot)).string(),
                                             FormatRobotFile(sub)));
  }
  return Status::Ok();
}

// Ground-truth vertices keyed as the team's: a split re-keys vertex i of
// the original graph as MakeKey(robot, i), so plain ids match by index.
StatusOr<std::map<Key, Pose3>> ReadGroundTruth(const std::string& path, const MultiRobotGraph& team) {
  auto gt = ReadG2o(path);
  if (!gt.ok()) return gt.status();
  std::map<Key, Pose3> out;
  for (const auto& sub : team.robots) {
    for (const auto& [key, pose] : sub.inner.poses()) {
      const Key plain = KeyRobot(key) && !gt->graph.HasPose(key) ? KeyIndex(key) : key;
      if (gt->graph.HasPose(plain)) out[key] = gt->graph.pose(plain);
    }
  }
  return out;
}

}  // namespace

StatusOr<TeamData> PrepareTeamData(const SwarmScenario& scenario, const std::string& data_override,
                                   const std::string& out_dir) {
  TeamData data;
  std::string file = scenario.g2o_file;
  data.folder = scenario.g2o_folder;
  std::string recording = scenario.dataset;
  if (!data_override.empty()) {
    recording = fs::exists(fs::path(data_override) / "dataset.yaml") ? data_override : "";
  }
  if (!recording.empty()) {
    auto dataset = ReadDataset(recording);
    if (!dataset.ok()) return dataset.status();
    data.folder = fs::absolute(recording).string();
    data.recording = std::move(*dataset);
    return data;
  }
  if (scenario.simulation && data_override.empty()) {
    return InvalidArgument(fmt::format("scenario {} is a simulation: pass --data DIR, a recording made by "
                                       "cmap sim --scenario", scenario.name));
  }
  if (!data_override.empty()) {
    const bool is_file = fs::is_regular_file(data_override);
    file = is_file ? data_override : "";
    data.folder = is_file ? "" : data_override;
  }
  if (!file.empty()) {
    if (scenario.split_robots < 1) return InvalidArgument(file + ": a single graph needs data.split_robots");
    data.folder = (fs::path(out_dir) / "data").string();
    CMAP_RETURN_IF_ERROR(WriteSplit(file, scenario.split_robots, data.folder));
  }
  data.folder = fs::absolute(data.folder).string();
  auto team = ReadMultiRobotFolder(data.folder);
  if (!team.ok()) return team.status();
  data.team = std::move(*team);
  if (!scenario.ground_truth_g2o.empty()) {
    auto gt = ReadGroundTruth(scenario.ground_truth_g2o, data.team);
    if (!gt.ok()) return gt.status();
    data.ground_truth = std::move(*gt);
  }
  return data;
}

}  // namespace cmap::peers

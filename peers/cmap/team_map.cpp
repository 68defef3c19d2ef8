#include "cmap/team_map.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <thread>

#include "cmap/paths.h"
#include "evaluation/team_accuracy.h"
#include "io/g2o_io.h"
#include "io/key_stamps.h"
#include "io/trajectory_interpolation.h"
#include "peers/peer/peer_config.h"
#include "common/clock.h"
#include "map/map_io.h"
#include "map/team_map.h"
#include "mapping/keyframe_chunks.h"

namespace cmap::cli {
namespace {

namespace fs = std::filesystem;

const char* const kPoseSetNames[] = {"ground_truth_poses", "odometry_poses", "optimised_poses"};

bool InTeamMap(const TeamMapRequest& request, RobotId robot) {
  return request.robots.empty() || request.robots.count(robot) > 0;
}

struct RobotChunks {
  std::vector<map::MapChunk> chunks;
  int skipped = 0;  // keyframes without a scan, or whose scans left nothing in range
};

// One robot's chunk for each of its keys in the estimate.
RobotChunks BuildRobotChunks(const TeamMapRequest& request, const RobotDataset& robot) {
  mapping::KeyframeChunkOptions options;
  options.window_s = request.chunk_window_s;
  options.scan_stride = request.scan_stride;
  options.chunk.voxel_size_m = request.voxel_size_m;
  RobotChunks out;
  for (const auto& [key, pose] : request.estimate) {
    const auto stamp = request.stamps.find(key);
    if (KeyRobot(key) != robot.id || stamp == request.stamps.end()) continue;
    auto chunk = mapping::BuildKeyframeChunk(robot, key, stamp->second, options);
    if (chunk.ok())
      out.chunks.push_back(std::move(*chunk));
    else
      ++out.skipped;
  }
  return out;
}

// Every team robot's chunks, `threads` robots at a time, in key order.
RobotChunks BuildAllChunks(const TeamMapRequest& request) {
  std::vector<const RobotDataset*> robots;
  for (const RobotDataset& r : request.dataset->robots)
    if (InTeamMap(request, r.id)) robots.push_back(&r);
  std::vector<RobotChunks> per_robot(robots.size());
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < std::max(1, request.threads); ++t) {
    pool.emplace_back([&] {
      for (std::size_t i = next++; i < robots.size(); i = next++)
        per_robot[i] = BuildRobotChunks(request, *robots[i]);
    });
  }
  for (auto& t : pool) t.join();
  RobotChunks all;
  for (RobotChunks& r : per_robot) {
    all.skipped += r.skipped;
    for (auto& c : r.chunks) all.chunks.push_back(std::move(c));
  }
  return all;
}

// The three pose sets at the chunks' keyframes: the truth, odometry from the
// true start (T_world_odom * T_odom_body), and the estimate aligned onto the
// world as the ATE is (T_world_team).
std::vector<map::PoseSet> PoseSets(const TeamMapRequest& request,
                                   const std::vector<map::MapChunk>& chunks) {
  std::vector<map::PoseSet> sets(3);
  for (int i = 0; i < 3; ++i) sets[static_cast<std::size_t>(i)].name = kPoseSetNames[i];
  std::map<RobotId, std::optional<Pose3>> T_world_odom;  // once per robot, not per chunk
  for (const RobotDataset& r : request.dataset->robots) T_world_odom[r.id] = WorldFromOdometry(r);
  for (const map::MapChunk& c : chunks) {
    for (const RobotDataset& r : request.dataset->robots) {
      if (r.id != c.robot) continue;
      auto truth = PoseAt(r.groundtruth, c.stamp_s, kEvaluationMaxGap_s);
      auto odometry = PoseAt(r.odometry, c.stamp_s, kEvaluationMaxGap_s);
      if (!truth.ok() || !odometry.ok() || !T_world_odom[r.id]) continue;  // not scored: no truth at its stamp
      sets[0].T_world_keyframe[c.keyframe] = *truth;
      sets[1].T_world_keyframe[c.keyframe] = *T_world_odom[r.id] * *odometry;
      sets[2].T_world_keyframe[c.keyframe] = request.T_world_team * request.estimate.at(c.keyframe);
    }
  }
  return sets;
}

StatusOr<std::optional<map::ElevationGrid>> TrueElevation(const TeamMapRequest& request) {
  if (request.dataset->groundtruth_elevation.empty()) return std::optional<map::ElevationGrid>();
  auto grid = map::ReadElevationGeoTiff(
      (fs::path(request.data_dir) / request.dataset->groundtruth_elevation).string());
  if (!grid.ok()) return grid.status();
  return std::optional(std::move(*grid));
}

std::optional<map::Box> TrueBox(const Dataset& dataset) {
  if (!dataset.reference_box) return std::nullopt;
  return map::Box{dataset.reference_box->center_m, dataset.reference_box->yaw_rad,
                  dataset.reference_box->size_m};
}

Status WriteMapFiles(const std::string& out_dir, const map::MapAtPoses& map,
                     const map::MapAtPoses* odometry) {
  auto dir = PrepareOutputDir((fs::path(out_dir) / "map").string(), ".cmap-map");
  if (!dir.ok()) return dir.status();
  const fs::path d(dir->path);
  CMAP_RETURN_IF_ERROR(map::WriteCloudPly((d / "cloud.ply").string(), map.cloud));
  CMAP_RETURN_IF_ERROR(map::WriteCloudPcd((d / "cloud.pcd").string(), map.cloud));
  CMAP_RETURN_IF_ERROR(map::WriteElevationGeoTiff((d / "elevation.tif").string(), map.elevation));
  CMAP_RETURN_IF_ERROR(map::WriteElevationPng((d / "elevation.png").string(), map.elevation));
  if (!odometry) return Status::Ok();  // a recording without ground truth: no true start to dead-reckon from
  CMAP_RETURN_IF_ERROR(map::WriteElevationGeoTiff((d / "elevation_odometry.tif").string(), odometry->elevation));
  return map::WriteElevationPng((d / "elevation_odometry.png").string(), odometry->elevation);
}

// The scored fields of the JSON object (see team_map.h).
void AddScores(const map::TeamMapScores& scores, nlohmann::json* j) {
  nlohmann::json rmse, coverage, box_size, box_corner;
  for (const map::MapScore& s : scores.maps) {
    if (s.elevation) {
      rmse[s.name] = s.elevation->rmse_m;
      coverage[s.name] = s.elevation->coverage;
      (*j)["elevation_cells_compared"] = s.elevation->cells_compared;
    }
    box_size[s.name] = s.box_error ? nlohmann::json(s.box_error->max_abs_size_error_m) : nullptr;
    if (s.box_fit) {
      const Eigen::Vector3d& size = s.box_fit->box.size_m;
      (*j)["box_fit"][s.name] = {{"size_m", {size.x(), size.y(), size.z()}},
                                 {"box_points", s.box_fit->box_points},
                                 {"ground_points", s.box_fit->ground_points}};
    }
    box_corner[s.name] = s.box_error ? nlohmann::json(s.box_error->max_corner_error_m) : nullptr;
    if (!s.box_failure.empty()) (*j)["box_failures"][s.name] = s.box_failure;
  }
  if (!rmse.empty()) (*j)["elevation_rmse_m"] = rmse;
  if (!coverage.empty()) (*j)["elevation_coverage"] = coverage;
  if (!scores.elevation_failure.empty()) (*j)["elevation_failure"] = scores.elevation_failure;
  if (!box_size.empty()) (*j)["box_size_error_m"] = box_size;
  if (!box_corner.empty()) (*j)["box_corner_error_m"] = box_corner;
}

// How far each pose set's keyframes are from the true ones in what moves
// heights: RMS height error (m) and tilt (deg, the angle between the body z
// axes), and the RMS horizontal error (m). Why a map is off, at a glance.
nlohmann::json PoseErrors(const std::vector<map::PoseSet>& sets) {
  nlohmann::json out;
  const auto& truth = sets[0].T_world_keyframe;
  for (std::size_t i = 1; i < sets.size(); ++i) {
    double z2 = 0.0, xy2 = 0.0, tilt2 = 0.0;
    for (const auto& [key, T] : sets[i].T_world_keyframe) {
      const Pose3& G = truth.at(key);
      const Eigen::Vector3d d = T.translation - G.translation;
      z2 += d.z() * d.z();
      xy2 += d.head<2>().squaredNorm();
      const double c = std::clamp(T.R().col(2).dot(G.R().col(2)), -1.0, 1.0);
      tilt2 += std::pow(std::acos(c) * 180.0 / M_PI, 2);
    }
    const double n = std::max<double>(1.0, static_cast<double>(sets[i].T_world_keyframe.size()));
    out[sets[i].name] = {{"height_rmse_m", std::sqrt(z2 / n)},
                         {"horizontal_rmse_m", std::sqrt(xy2 / n)},
                         {"tilt_rmse_deg", std::sqrt(tilt2 / n)}};
  }
  return out;
}

// The peers' final estimates (each robot's own poses from its estimate.g2o)
// and their vertices' stamps (beside it).
StatusOr<std::map<Key, Pose3>> PeerEstimates(const std::string& out_dir, const peers::SwarmResult& result,
                                             std::map<Key, double>* stamps) {
  std::map<Key, Pose3> estimate;
  for (const peers::RobotReport& r : result.robots) {
    auto g2o = ReadG2o((fs::path(out_dir) / r.name / "estimate.g2o").string());
    if (!g2o.ok()) return g2o.status();
    for (const auto& [key, pose] : g2o->graph.poses())
      if (KeyRobot(key) == r.robot) estimate[key] = pose;
    auto own = ReadKeyStamps((fs::path(out_dir) / r.name / kVertexStampsFile).string());
    if (!own.ok()) return own.status();
    stamps->insert(own->begin(), own->end());
  }
  return estimate;
}

// The map of a recording without ground truth: the estimate alone, in the
// team's frame, written but not scored.
// The maps' grids as the peers' `map:` options set them. The box fit's
// defaults took rough ground within 1.2 m of a 1 m box for box (a 2 m box at
// ground-truth poses on lunar_team): 15 cm above the ground and 0.3 m of
// margin found it within 0.15 m on 40 s of lunar_team.
map::TeamMapOptions MapOptions(const TeamMapRequest& request) {
  map::TeamMapOptions options;
  options.voxels.voxel_size_m = request.voxel_size_m;
  options.elevation.cell_size_m = request.elevation_cell_size_m;
  options.box_fit.min_height_above_ground_m = 0.15;
  options.box_search_margin_m = 0.3;
  return options;
}

// What every map reports, scored or not: its size and what it took.
nlohmann::json MapSize(const map::TeamMaps& maps, int chunks_skipped) {
  const map::MapAtPoses& optimised = maps.maps.back();
  return {{"voxels", optimised.cloud.size()},
          {"elevation_cells", optimised.elevation.num_observed()},
          {"chunks", maps.chunks},
          {"chunks_skipped", chunks_skipped},
          {"chunk_bytes_total", maps.chunk_bytes},
          {"replace_seconds", optimised.replace_seconds}};
}

StatusOr<nlohmann::json> UnscoredTeamMap(const TeamMapRequest& request, RobotChunks chunks, double t0) {
  map::PoseSet optimised{kPoseSetNames[2], {}};
  for (const map::MapChunk& c : chunks.chunks) optimised.T_world_keyframe[c.keyframe] = request.estimate.at(c.keyframe);
  auto maps = map::BuildTeamMaps(std::move(chunks.chunks), std::span<const map::PoseSet>(&optimised, 1),
                                 MapOptions(request));
  if (!maps.ok()) return maps.status();
  const map::MapAtPoses& map = maps->maps.back();
  nlohmann::json j = MapSize(*maps, chunks.skipped);
  j["scored"] = false;
  if (!request.out_dir.empty()) CMAP_RETURN_IF_ERROR(WriteMapFiles(request.out_dir, map, nullptr));
  j["build_seconds"] = SteadySeconds() - t0;
  return j;
}

}  // namespace

bool HasGroundTruth(const Dataset& dataset) {
  return std::any_of(dataset.robots.begin(), dataset.robots.end(),
                     [](const RobotDataset& r) { return r.has_groundtruth(); });
}

StatusOr<nlohmann::json> BuildTeamMap(const TeamMapRequest& request) {
  const double t0 = SteadySeconds();
  RobotChunks chunks = BuildAllChunks(request);
  if (chunks.chunks.empty())
    return FailedPrecondition("team map: no keyframe chunk could be built");
  if (!request.scored) return UnscoredTeamMap(request, std::move(chunks), t0);
  const std::vector<map::PoseSet> sets = PoseSets(request, chunks.chunks);
  // A chunk at a stamp ground truth does not reach is placed by no set.
  std::erase_if(chunks.chunks, [&](const map::MapChunk& c) { return !sets[0].T_world_keyframe.count(c.keyframe); });
  const map::TeamMapOptions options = MapOptions(request);
  auto maps = map::BuildTeamMaps(std::move(chunks.chunks), sets, options);
  if (!maps.ok()) return maps.status();
  const map::MapAtPoses& optimised = maps->maps.back();
  nlohmann::json j = MapSize(*maps, chunks.skipped);
  j["keyframe_pose_errors"] = PoseErrors(sets);
  auto truth_elevation = TrueElevation(request);
  if (!truth_elevation.ok()) return truth_elevation.status();
  const map::MapTruth truth{*truth_elevation ? &**truth_elevation : nullptr,
                            TrueBox(*request.dataset)};
  auto scores = map::ScoreTeamMaps(maps->maps, truth, options);
  if (!scores.ok()) return scores.status();
  AddScores(*scores, &j);
  if (!request.out_dir.empty())
    CMAP_RETURN_IF_ERROR(WriteMapFiles(request.out_dir, optimised, &maps->maps[1]));
  j["build_seconds"] = SteadySeconds() - t0;
  return j;
}

StatusOr<nlohmann::json> SwarmTeamMap(const std::string& data_dir, const peers::SwarmScenario& scenario,
                                      const std::string& out_dir, const peers::SwarmResult& result) {
  auto dataset = ReadDataset(data_dir);
  if (!dataset.ok()) return dataset.status();
  std::map<Key, double> stamps;
  auto estimate = PeerEstimates(out_dir, result, &stamps);
  if (!estimate.ok()) return estimate.status();
  const peers::RobotReport& first = result.robots.front();
  auto config = peers::LoadPeerConfig(
      (fs::path(scenario.peer_config_dir) / (first.name + ".yaml")).string());
  if (!config.ok()) return config.status();
  std::set<RobotId> connected;
  std::uint64_t chunk_bytes = 0;
  for (const peers::RobotReport& r : result.robots) {
    if (r.separators > 0) connected.insert(r.robot);
    chunk_bytes += r.chunk_bytes_sent;
  }
  auto accuracy = EvaluateTeam(*dataset, *estimate, stamps, connected);
  const bool scored = HasGroundTruth(*dataset);
  if (scored && !accuracy.ok()) return accuracy.status();
  TeamMapRequest request;
  request.scored = scored;
  request.dataset = &*dataset;
  request.data_dir = data_dir;
  request.stamps = std::move(stamps);
  request.chunk_window_s = config->front_end.keyframe_period_s;
  request.estimate = std::move(*estimate);
  request.T_world_team = scored ? accuracy->T_world_team : Pose3();
  request.robots = connected;
  request.voxel_size_m = config->map.voxel_size_m;
  request.scan_stride = config->map.scan_stride;
  request.elevation_cell_size_m = config->map.elevation_cell_size_m;
  request.out_dir = out_dir;
  auto j = BuildTeamMap(request);
  if (!j.ok()) return j.status();
  (*j)["chunk_bytes_total"] = chunk_bytes;
  return j;
}

}  // namespace cmap::cli

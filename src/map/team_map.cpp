#include "map/team_map.h"

#include <fmt/format.h>

#include <chrono>

namespace cmap::map {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// The poses of `chunks` in `set`, or INVALID_ARGUMENT naming the first one missing.
StatusOr<std::map<Key, Pose3>> PosesOfChunks(const std::vector<Key>& keys, const PoseSet& set) {
  std::map<Key, Pose3> poses;
  for (Key key : keys) {
    const auto it = set.T_world_keyframe.find(key);
    if (it == set.T_world_keyframe.end())
      return InvalidArgument(
          fmt::format("pose set {} has no pose for chunk {}", set.name, KeyToString(key)));
    poses.emplace(key, it->second);
  }
  return poses;
}

// The voxel map's chunks fused into a new elevation map.
StatusOr<ElevationGrid> Elevation(const VoxelMap& voxels, const ElevationMapOptions& options) {
  auto elevation = ElevationMap::Create(options);
  if (!elevation.ok()) return elevation.status();
  const std::vector<PlacedChunk> placed = voxels.PlacedChunks();
  CMAP_RETURN_IF_ERROR(elevation->Rebuild(placed));
  return elevation->ToGrid();
}

// Step 1: the chunks at the first pose set.
StatusOr<VoxelMap> PlaceFirst(std::vector<MapChunk> chunks, const std::map<Key, Pose3>& poses,
                              const VoxelMapOptions& options) {
  auto voxels = VoxelMap::Create(options);
  if (!voxels.ok()) return voxels.status();
  for (MapChunk& chunk : chunks) {
    const Pose3 pose = poses.at(chunk.keyframe);
    CMAP_RETURN_IF_ERROR(voxels->AddChunk(std::move(chunk), pose));
  }
  return voxels;
}

std::optional<ElevationComparison> At(const std::vector<ElevationComparison>& all, std::size_t i) {
  return i < all.size() ? std::optional(all[i]) : std::nullopt;
}

// The box fitted in `cloud` about the true box, and its errors, into `score`.
void ScoreBox(const VoxelCloud& cloud, const Box& truth, const TeamMapOptions& options,
              MapScore* score) {
  BoxPrior prior;
  prior.centre_xy_in_world = truth.centre_in_world.head<2>();
  prior.search_radius_m = 0.5 * truth.size_m.head<2>().norm() + options.box_search_margin_m;
  auto fit = FitReferenceBox(cloud.points_in_world, prior, options.box_fit, cloud.point_count);
  if (!fit.ok()) {
    score->box_failure = fit.status().message();
    return;
  }
  score->box_fit = *fit;
  score->box_error = CompareBoxes(fit->box, truth);
}

}  // namespace

bool TeamMapOptions::IsValid(std::string* why) const {
  if (!voxels.IsValid(why) || !elevation.IsValid(why) || !box_fit.IsValid(why)) return false;
  if (!(box_search_margin_m >= 0.0 && box_search_margin_m <= 10.0)) {
    if (why)
      *why = fmt::format("team map box_search_margin_m {} not in [0, 10]", box_search_margin_m);
    return false;
  }
  return true;
}

StatusOr<TeamMaps> BuildTeamMaps(std::vector<MapChunk> chunks, std::span<const PoseSet> pose_sets,
                                 const TeamMapOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument(why);
  if (pose_sets.empty() || chunks.empty())
    return InvalidArgument("team map: needs at least one chunk and one pose set");
  TeamMaps out;
  std::vector<Key> keys;
  for (const MapChunk& c : chunks) {
    keys.push_back(c.keyframe);
    out.chunk_points += c.size();
    out.chunk_bytes += std::int64_t{c.size()} * (c.has_rgb() ? 15 : 12);
  }
  out.chunks = static_cast<int>(chunks.size());
  std::vector<std::map<Key, Pose3>> poses;
  for (const PoseSet& set : pose_sets) {
    auto p = PosesOfChunks(keys, set);
    if (!p.ok()) return p.status();
    poses.push_back(std::move(*p));
  }
  auto voxels = PlaceFirst(std::move(chunks), poses[0], options.voxels);
  if (!voxels.ok()) return voxels.status();
  for (std::size_t i = 0; i < pose_sets.size(); ++i) {
    MapAtPoses map{pose_sets[i].name, {}, {}, 0.0};
    if (i > 0) {
      const auto start = std::chrono::steady_clock::now();
      auto moved = voxels->UpdatePoses(poses[i]);
      if (!moved.ok()) return moved.status();
      map.replace_seconds = SecondsSince(start);
    }
    map.cloud = voxels->Cloud();
    auto elevation = Elevation(*voxels, options.elevation);
    if (!elevation.ok()) return elevation.status();
    map.elevation = std::move(*elevation);
    out.maps.push_back(std::move(map));
  }
  return out;
}

StatusOr<TeamMapScores> ScoreTeamMaps(std::span<const MapAtPoses> maps, const MapTruth& truth,
                                      const TeamMapOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument(why);
  TeamMapScores scores;
  std::vector<ElevationComparison> elevation;
  if (truth.elevation != nullptr && !maps.empty()) {
    std::vector<const ElevationGrid*> grids;
    for (const MapAtPoses& m : maps) grids.push_back(&m.elevation);
    auto compared = CompareElevation(grids, *truth.elevation);
    if (compared.ok())
      elevation = std::move(*compared);
    else
      scores.elevation_failure = compared.status().message();
  }
  for (std::size_t i = 0; i < maps.size(); ++i) {
    MapScore score{maps[i].name, At(elevation, i), std::nullopt, std::nullopt, {}};
    if (truth.box) ScoreBox(maps[i].cloud, *truth.box, options, &score);
    scores.maps.push_back(std::move(score));
  }
  return scores;
}

}  // namespace cmap::map

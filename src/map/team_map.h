// The team map built several ways from the same chunks, and scored (issue 13).
//
// The seed paper judges collaborative mapping by one map placed three ways:
// at ground-truth poses (the floor this pipeline can reach: whatever error is
// left is the sensor's and the fusion's), at odometry poses (what a robot has
// without the team) and at the optimised poses (what the team reached). The
// chunks (map_chunk.h) never change; only the poses do, so one VoxelMap is
// placed at each pose set in turn (VoxelMap::UpdatePoses, the incremental
// re-placement the peers use after a round) and an ElevationMap is rebuilt
// from it each time.
//
// Scores against ground truth (map_metrics.h), when given: each map's
// elevation RMSE and coverage over the cells that every map observes, so the
// maps are compared on the same ground; the reference box fitted in each map's
// voxel cloud, about the true box, and its size and corner errors.
//
// Pure functions of their arguments; thread-safe. Failures are values.
#pragma once

#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"
#include "graph/key.h"
#include "map/elevation_map.h"
#include "map/map_chunk.h"
#include "map/map_metrics.h"
#include "map/voxel_map.h"

namespace cmap::map {

struct TeamMapOptions {
  VoxelMapOptions voxels;
  ElevationMapOptions elevation;
  BoxFitOptions box_fit;
  // The box is searched within its true half diagonal plus this margin (m)
  // of its true centre: a map that displaces it further has lost it.
  double box_search_margin_m = 0.5;

  bool IsValid(std::string* why) const;
};

// One way of placing the chunks: T_world_keyframe by keyframe Key.
struct PoseSet {
  std::string name;  // e.g. "optimised_poses"
  std::map<Key, Pose3> T_world_keyframe;
};

// The map at one pose set.
struct MapAtPoses {
  std::string name;
  VoxelCloud cloud;
  ElevationGrid elevation;
  double replace_seconds = 0.0;  // wall time of placing the chunks (UpdatePoses; 0 for the first)
};

struct TeamMaps {
  std::vector<MapAtPoses> maps;  // in the order of the pose sets
  int chunks = 0;
  std::int64_t chunk_points = 0;
  std::int64_t chunk_bytes = 0;  // the chunks' payload: 12 bytes a point, 3 more with colour
};

// Places `chunks` (moved in) at each pose set in turn. Every chunk must have
// a pose in every set (INVALID_ARGUMENT naming the keyframe otherwise); a
// pose set may hold poses for other keyframes, which are ignored. Fails with
// INVALID_ARGUMENT on invalid options, no pose set or no chunk, and with the
// maps' error when they refuse a chunk or a pose.
StatusOr<TeamMaps> BuildTeamMaps(std::vector<MapChunk> chunks, std::span<const PoseSet> pose_sets,
                                 const TeamMapOptions& options);

// Ground truth to score against; either part may be absent.
struct MapTruth {
  const ElevationGrid* elevation = nullptr;
  std::optional<Box> box;
};

struct MapScore {
  std::string name;
  std::optional<ElevationComparison> elevation;  // with a true elevation and cells in common
  std::optional<BoxFit> box_fit;                 // with a true box found in this map
  std::optional<BoxError> box_error;
  std::string box_failure;  // why no box was fitted (FitReferenceBox's message), else empty
};

struct TeamMapScores {
  std::vector<MapScore> maps;     // in the order of `maps`
  std::string elevation_failure;  // why no elevation was compared, else empty
};

// Scores each map against `truth` (see the file comment). Degenerate cases
// (nothing in common, the box not found) are reported in the result, not as
// errors; fails only on invalid options.
StatusOr<TeamMapScores> ScoreTeamMaps(std::span<const MapAtPoses> maps, const MapTruth& truth,
                                      const TeamMapOptions& options);

}  // namespace cmap::map

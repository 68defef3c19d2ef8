// `cmap map`'s team map: every robot's keyframe chunks from its recording
// (mapping/keyframe_chunks.h), placed three ways and scored against the
// dataset's ground truth (map/team_map.h), as the `map` object of
// `cmap map --json`, and the optimised map's files.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "common/status.h"
#include "geometry/pose3.h"
#include "graph/key.h"
#include "io/dataset.h"
#include "peers/swarm/launcher.h"

namespace cmap::cli {

// Whether any robot of `dataset` has ground truth to score against.
bool HasGroundTruth(const Dataset& dataset);

struct TeamMapRequest {
  const Dataset* dataset = nullptr;  // borrowed for the call
  std::string data_dir;              // where the dataset's groundtruth_elevation file is
  // Each keyframe's chunk holds the scans within chunk_window_s about its
  // stamp (the front end's keyframe_period_s).
  std::map<Key, double> stamps;
  double chunk_window_s = 1.0;
  // The team's estimate (T_team_body by vertex key) and its alignment onto
  // the world (evaluation only: EvaluateTeam's T_world_team, the one the ATE
  // uses; a yaw-and-translation alignment was tried and left the maps worse,
  // as the estimate's own tilt errors then show in full).
  std::map<Key, Pose3> estimate;
  Pose3 T_world_team;
  // False for a recording without ground truth: the optimised map alone, in
  // the team's frame (T_world_team unused), unscored.
  bool scored = true;
  std::set<RobotId> robots;  // whose chunks make the map (empty: every robot)
  // The chunks' grid and every scan_stride-th scan of a keyframe's period,
  // and the elevation cells: the peers' `map:` options (PeerMapOptions), so
  // that this is the map the peers build over DDS.
  double voxel_size_m = 0.2;
  int scan_stride = 2;
  double elevation_cell_size_m = 0.2;
  // Writes OUT/map/{cloud.ply, cloud.pcd, elevation.tif, elevation.png} of
  // the optimised map and elevation_odometry.{tif,png} of the odometry one
  // (for the report's before/after); empty: none.
  std::string out_dir;
  int threads = 2;  // robots whose chunks are built at once
};

// The JSON object:
//   {voxels, elevation_cells, chunks, chunks_skipped, chunk_bytes_total,
//    replace_seconds, build_seconds,
//    keyframe_pose_errors: {odometry_poses, optimised_poses: {height_rmse_m,
//                           horizontal_rmse_m, tilt_rmse_deg}},
//    elevation_rmse_m: {ground_truth_poses, odometry_poses, optimised_poses},
//    elevation_coverage: {...the same three}, elevation_cells_compared,
//    box_size_error_m: {...the same three}, box_corner_error_m: {...},
//    box_fit: {<pose set>: {size_m, box_points, ground_points}},
//    box_failures: {<pose set>: why}}
// voxels and elevation_cells are the optimised map's; replace_seconds the
// UpdatePoses from the odometry to the optimised poses; the elevation and box
// fields only when the dataset has that ground truth (a box error null, with
// its reason in box_failures, for a map where the box was not found). Fails
// when no chunk can be built, a map refuses a chunk, the ground-truth
// elevation cannot be read, or a file cannot be written.
StatusOr<nlohmann::json> BuildTeamMap(const TeamMapRequest& request);

// BuildTeamMap after a `cmap swarm` run on the recording in `data_dir`: at
// the peers' final estimates (OUT/<robot>/estimate.g2o), with the peers'
// `map:` options (the scenario's peer config of the first robot), of the
// robots with separators, aligned as the swarm's ATE is, written to
// OUT/map/. Each peer built its own over DDS into OUT/<robot>/map/; they
// agree to within a voxel (TeamMapOverDds). chunk_bytes_total is what the
// peers sent of chunks over DDS. Fails like BuildTeamMap, or when a file
// cannot be read.
StatusOr<nlohmann::json> SwarmTeamMap(const std::string& data_dir, const peers::SwarmScenario& scenario,
                                      const std::string& out_dir, const peers::SwarmResult& result);

}  // namespace cmap::cli

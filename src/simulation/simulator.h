// The simulator: runs a Scenario and writes a dataset (docs/DATASET.md).
//
// Method, per run:
//  1. plan every robot's path (trajectory.h) and generate the world around the corridors,
//     so big rocks never sit on a path (world.h);
//  2. lift the paths onto the terrain at each scan's time and at the odometry rate
//     (ground truth), each robot from its own start (recording.h);
//  3. integrate drifting odometry from the ground truth at the odometry rate (odometry.h)
//     and stamp scans, odometry and ground truth on their clocks;
//  4. simulate inter-robot detections on the team clock (detections.h), stamped on the
//     observer's;
//  5. ray cast every scan (sensors.h) on `num_threads` workers and write it;
//  6. sample the true top surface over the driven area into groundtruth_elevation.tif
//     (groundtruth_elevation.h), for scoring maps, unless the recording has no ground truth.
// Each robot's odometry, detections, scan stamps and each scan draw from their own random
// stream derived from the seed, so the output is identical for a given seed whatever the
// thread count.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "io/dataset.h"
#include "simulation/groundtruth_elevation.h"
#include "simulation/recording.h"
#include "simulation/scenario.h"
#include "simulation/world.h"

namespace cmap::sim {

struct RobotSummary {
  std::string name;
  int frames = 0;
  double path_length_m = 0.0;
  double relative_drift_percent = 0.0;  // RelativeDriftPercent over 50 and 100 m segments
  double endpoint_drift_percent = 0.0;  // final position error / path length
  int detections = 0;
};

// What the simulator knows of one robot whether or not the dataset gets it (recording.h
// names the clocks).
struct RobotTruth {
  RobotRecording recording;
  Trajectory at_scans;     // T_world_body at each scan's nominal time, team clock
  Trajectory at_odometry;  // T_world_body at each odometry sample, team clock
  Pose3 T_world_odom;
};

// Everything but the scans: the world, the dataset's metadata and trajectories, summaries.
struct SimulatedTeam {
  World world;
  Dataset dataset;  // scan_paths sized but empty (set when written)
  std::vector<RobotSummary> robots;
  std::vector<RobotTruth> truth;  // one per robot, in the dataset's order
};

// Steps 1-4 for `scenario` (which must be valid). Deterministic in scenario.seed.
SimulatedTeam SimulateTeam(const Scenario& scenario);

struct SimulationProgress {
  int scans_done = 0;
  int scans_total = 0;
  double elapsed_s = 0.0;
};

struct SimulationOptions {
  std::string out_dir;
  int num_threads = 2;
  GroundTruthElevationOptions groundtruth_elevation;  // step 6
  // Called on the calling thread about every 0.2 s and once at the end; may be empty.
  std::function<void(const SimulationProgress&)> progress;
};

struct SimulationSummary {
  std::vector<RobotSummary> robots;
  int num_rocks = 0;
  int num_craters = 0;
  int scans = 0;
  double mean_points_per_scan = 0.0;
  double world_s = 0.0;                     // wall time of steps 1-4
  double scans_s = 0.0;                     // wall time of step 5 (ray casting and writing)
  double groundtruth_elevation_s = 0.0;     // wall time of step 6
  double ray_cast_ms_per_lidar_scan = 0.0;  // thread CPU time per lidar scan, no IO
  double ray_cast_ms_per_stereo_frame = 0.0;
};

// Runs the whole scenario into options.out_dir (created if missing). Errors: invalid
// options (also of the ground-truth elevation), or an IO error naming the file; a failed run may leave a partial directory.
StatusOr<SimulationSummary> RunSimulation(const Scenario& scenario,
                                          const SimulationOptions& options);

}  // namespace cmap::sim

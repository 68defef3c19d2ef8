// Scenario: everything `cmap sim` needs to produce a dataset, loaded from a YAML file
// (configs/scenarios/*.yaml; docs/DATASET.md documents the schema).
//
// Defaults live in the option structs' initialisers (world.h, trajectory.h, odometry.h,
// detections.h, recording.h and io/dataset.h for the sensor intrinsics); a file sets only what differs.
// Loading is strict: an unknown or misspelt key, a wrong type, a duplicate robot name or id, a
// peer that names no robot, or a value out of range is an error naming the file, the line and
// the key. Lengths in metres, angles in degrees where the key says _deg.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"
#include "io/dataset.h"
#include "simulation/detections.h"
#include "simulation/odometry.h"
#include "simulation/recording.h"
#include "simulation/trajectory.h"
#include "simulation/world.h"

namespace cmap::sim {

struct RobotOptions {
  std::string name;  // unique; also the dataset directory and frame prefix
  int id = 0;        // unique, >= 0
  std::string platform;
  ChassisOptions chassis;
  SensorCalib sensor;  // kind, rate_hz, T_body_sensor, intrinsics (frame is derived)
  PathOptions trajectory;
  OdometryNoiseOptions odometry;
  DetectorOptions detector;
};

// The team section: which robots run as cmap-peer processes under `cmap swarm`.
struct TeamOptions {
  std::string name = "team";
  std::vector<std::string> peers;  // robot names; empty means every robot
};

// Outliers injected on request, to test their rejection (issue 15).
struct OutlierOptions {
  // False inter-robot detections over the whole team, spread evenly over
  // the observers (SimulateFalseDetections).
  int false_detections = 0;
  // False team matches over the whole team, spread evenly over the peers. Not in the
  // recording: `cmap swarm` has each peer add its share to its own matches
  // (peers/peer/false_team_matches.h); cmap sim only checks the number.
  int false_team_matches = 0;
};

struct Scenario {
  std::string name;
  std::string source_path;  // the file it was loaded from
  uint64_t seed = 1;
  double duration_s = 300.0;  // recording stops at this time or at the end of the path
  WorldOptions world;
  std::vector<RobotOptions> robots;
  TeamOptions team;
  OutlierOptions outliers;
  RecordingOptions recording;  // absent from the file: the idealised recording

  bool IsValid(std::string* error) const;
};

StatusOr<Scenario> LoadScenario(const std::string& path);

// The sensor link -> optical frame rotation (z forward, x right, y down) that stereo sensors
// append to their mount rotation, as in ROS camera drivers.
Eigen::Matrix3d LinkToOpticalRotation();

}  // namespace cmap::sim

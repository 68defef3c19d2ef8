// `cmap import kitti`: one KITTI odometry sequence (or a slice of it) appended as one robot
// to a CMAP dataset (docs/DATASET.md, "KITTI odometry folders").
//
// Frames. The robot's body frame is the velodyne frame (x forward, y left, z up), so
// T_body_sensor is the identity and scans are copied point for point (the intensity column
// is dropped). Ground truth T_world_body(i) = Tr^-1 * P_i * Tr (kitti_sequence.h,
// VelodynePoses): the world is the velodyne frame at the sequence's scan 0, whatever the
// slice, so robots cut from one sequence share one world.
//
// Odometry. KITTI has no wheel odometry. With poses.txt the robot's odometry is its ground
// truth degraded by the simulator's drift model (sim::SimulateOdometry), synthetic odometry
// as multi-robot KITTI experiments use, drawn from a random stream derived from
// `odometry_seed` and the robot id (robots imported with one seed drift independently), and
// T_world_odom is written. Or `odometry_tum` names a T_odom_body TUM file to use instead
// (then no T_world_odom is written). Without either the import is refused.
//
// Failures are returned, naming the file or option: every refusal of ReadKittiSequence, a
// slice outside the sequence, a robot name or id already in the dataset (or a folder of
// that name already there), an unreadable dataset, an odometry file that does not span the
// slice's stamps, and IO errors. A failed import removes the robot folder it made and leaves
// dataset.yaml as it was. Not thread-safe against another writer of the same dataset.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "common/status.h"
#include "simulation/odometry.h"

namespace cmap::importers {

struct KittiImportOptions {
  std::string robot_name;        // the robot's name and folder in the dataset
  std::optional<int> robot_id;   // default: one above the dataset's highest id, 1 when new
  int from_scan = 0;             // first scan imported (inclusive)
  std::optional<int> to_scan;    // scan the slice stops before (exclusive); default: the end
  uint64_t odometry_seed = 0;
  sim::OdometryNoiseOptions odometry_noise;
  std::string odometry_tum;      // T_odom_body TUM file replacing synthetic odometry; empty: none
  // Called after each scan written, with the number written and the slice's size; may be empty.
  std::function<void(int done, int total)> progress;
};

struct KittiImportSummary {
  int robot_id = 0;
  int scans = 0;
  double first_stamp_s = 0.0;
  double last_stamp_s = 0.0;
  bool has_groundtruth = false;
  bool synthetic_odometry = false;
  bool created_dataset = false;  // dataset_dir had no dataset.yaml before
};

// Imports scans [from_scan, to_scan) of the KITTI folder `sequence_dir` into the dataset in
// `dataset_dir` (created, with its dataset.yaml, when it has none). Scan stamps are kept as
// times.txt has them, so slices keep their place on the sequence's clock.
StatusOr<KittiImportSummary> ImportKittiSequence(const std::string& sequence_dir,
                                                 const std::string& dataset_dir,
                                                 const KittiImportOptions& options);

}  // namespace cmap::importers

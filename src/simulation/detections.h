// Inter-robot detections: robot A sees robot B and measures B's pose relative to itself.
//
// A detection happens at an observer stamp when the target is within max_range_m of the
// observer's sensor, inside its field of view (azimuth within +-horizontal_fov_deg/2 of the
// body x axis, elevation within +-vertical_fov_deg/2 of the body xy plane) and the line of
// sight from the sensor to the target's centre (target_height_m above its body origin) is not
// blocked by terrain or rocks. The measurement is T_observer_target = T_true * ExpSE3(xi),
// xi ~ N(0, Sigma), Sigma = diag(s_t^2 I3, s_r^2 I3), s_t = translation_noise_m +
// translation_noise_per_m * range; Sigma is reported with it. Robots do not occlude each other
// (they are not part of the scene). Thread-safe given distinct Rngs.
#pragma once

#include <string>
#include <vector>

#include "io/dataset.h"
#include "simulation/random.h"
#include "simulation/scene.h"

namespace cmap::sim {

struct DetectorOptions {
  bool enabled = true;
  double rate_hz = 1.0;
  double max_range_m = 20.0;
  double horizontal_fov_deg = 360.0;
  double vertical_fov_deg = 60.0;
  double target_height_m = 0.3;
  double translation_noise_m = 0.05;
  double translation_noise_per_m = 0.005;
  double rotation_noise_rad = 0.02;
  bool IsValid(std::string* error) const;
};

// One robot as the detector sees it: its ground truth and sensor mount.
struct DetectableRobot {
  std::string name;
  // T_world_body, stamps increasing on a clock every robot shares (the simulator's team
  // clock, recording.h); not owned, must outlive the call.
  const Trajectory* groundtruth = nullptr;
  Pose3 T_body_sensor;
  DetectorOptions detector;
  // As an observer it looks at this stamp and every 1 / detector.rate_hz after it (the
  // robot's start; its ground truth may begin earlier, while it stands there).
  double first_look_s = 0.0;
};

// Whether `target_in_body` (observer body frame) passes range and field-of-view tests as seen
// from the sensor at `sensor_in_body`.
bool InFieldOfView(const DetectorOptions& detector, const Eigen::Vector3d& sensor_in_body,
                   const Eigen::Vector3d& target_in_body);

// The detections robot `observer` makes of every other robot. Stamps are the observer's
// ground-truth stamps within 1 ms of first_look_s plus multiples of 1 / rate_hz, at which
// the target's ground truth has a pose: its sample at that stamp (within 1 us), else the
// SE(3) interpolation between its samples either side (io/trajectory_interpolation.h); none
// outside the target's first and last stamp. Stamps are on the shared clock.
std::vector<RobotDetection> SimulateDetections(const Scene& scene, const DetectableRobot& observer,
                                               const std::vector<DetectableRobot>& robots,
                                               Rng& rng);

// `count` false detections by `observer`: each a relative pose to another
// robot at one of the observer's stamps (the target's pose there read as by
// SimulateDetections) at which the two were farther apart
// than twice max_range_m (so no true detection of that robot is near it),
// drawn to look plausible: in the field of view at 2 m to 0.8 max_range_m,
// any heading, level, with the covariance a true detection at that range
// reports. They test outlier rejection (issue 15); the dataset cannot tell
// them from true ones, which is the point, so a scorer compares each with
// the ground truth. Fewer than `count` when too few stamps qualify.
std::vector<RobotDetection> SimulateFalseDetections(const DetectableRobot& observer,
                                                    const std::vector<DetectableRobot>& robots,
                                                    int count, Rng& rng);

}  // namespace cmap::sim

// Sighting: one robot's detection of another, composed to the observer's
// nearest keyframe, on its way to the target robot, which alone knows its
// own keyframes and odometry and so completes it into a separator
// (RobotFrontEnd::ResolveSighting).
//
// Why two halves: a detection happens at a stamp of the observer's clock,
// between keyframes of both robots, and each robot's keyframes are chosen by
// its own motion; no robot can name the other's keyframe or compose the
// other's odometry, so each composes its own side.
//
// Frames: T_keyframe_target maps the target's body frame at stamp_s into the
// observer keyframe's body frame; covariance is of the right perturbation
// (T = T_true * ExpSE3(xi)) in [translation; rotation] order.
#pragma once

#include <cstdint>

#include "geometry/pose3.h"
#include "graph/key.h"

namespace cmap::mapping {

struct Sighting {
  Key observer_keyframe = 0;  // the observer's vertex nearest stamp_s
  RobotId target = 0;
  double stamp_s = 0.0;  // when the detection happened, observer's clock
  Pose3 T_keyframe_target;
  Matrix6d covariance = Matrix6d::Identity();
};

}  // namespace cmap::mapping

// Random SE(3) poses for consensus tests: a tangent vector of standard
// normal entries, the translation part scaled by `spread_m`. Deterministic
// for the generator's seed.
#pragma once

#include <random>

#include "geometry/pose3.h"

namespace cmap::testing {

inline Pose3 RandomPose(std::mt19937& rng, double spread_m) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d xi;
  for (int i = 0; i < 6; ++i) xi(i) = n(rng);
  xi.head<3>() *= spread_m;
  return ExpSE3(xi);
}

}  // namespace cmap::testing

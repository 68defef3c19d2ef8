// A sphere-like team problem for the consensus benchmarks, built in memory
// so that no dataset is needed: the shape of g2o's create_sphere (the
// sphere2500 benchmark) split into robots as the benchmarks split it.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include "consensus/partition.h"
#include "geometry/pose3.h"
#include "graph/robot_subgraph.h"

namespace cmap::benchmarks {

struct SphereTeam {
  std::vector<RobotSubgraph> robots;  // their inner graphs' poses are the current estimate
  std::map<Key, Pose3> poses;         // every robot's current poses, by (robot) key
};

// Pose j of ring r on a 10 m sphere, facing along its ring.
inline Pose3 SpherePose(int r, int j, int rings, int per_ring) {
  const double latitude = -std::numbers::pi / 2 + std::numbers::pi * (r + 0.5) / rings;
  const double longitude = 2 * std::numbers::pi * j / per_ring;
  const Eigen::Vector3d p =
      10.0 * Eigen::Vector3d(std::cos(latitude) * std::cos(longitude),
                             std::cos(latitude) * std::sin(longitude), std::sin(latitude));
  const Eigen::Quaterniond q(
      Eigen::AngleAxisd(longitude + std::numbers::pi / 2, Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(-latitude, Eigen::Vector3d::UnitX()));
  return Pose3(q, p);
}

// A tangent vector with N(0, sigma_m) translation and N(0, sigma_rad) rotation.
inline Vector6d Noise(double sigma_m, double sigma_rad, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d xi;
  for (int i = 0; i < 6; ++i) xi[i] = n(rng) * (i < 3 ? sigma_m : sigma_rad);
  return xi;
}

// Odometry along the spiral of rings and a loop closure from every pose to
// the one below it on the previous ring, measured with noise (0.05 m,
// 0.01 rad); the current poses are the true ones off by 0.2 m, 0.02 rad, so
// a solve has work to do. Split into `robots` contiguous blocks.
inline SphereTeam MakeSphereTeam(int rings, int per_ring, int robots, unsigned seed = 1) {
  std::mt19937 rng(seed);
  const int n = rings * per_ring;
  std::vector<Pose3> truth;
  for (int i = 0; i < n; ++i)
    truth.push_back(SpherePose(i / per_ring, i % per_ring, rings, per_ring));
  PoseGraph graph;
  for (int i = 0; i < n; ++i)
    (void)graph.AddPose(i, (truth[i] * ExpSE3(Noise(0.2, 0.02, rng))).Normalized());
  Matrix6d information = Matrix6d::Identity();
  information.topLeftCorner<3, 3>() *= 1.0 / (0.05 * 0.05);
  information.bottomRightCorner<3, 3>() *= 1.0 / (0.01 * 0.01);
  auto add = [&](int from, int to, ConstraintKind kind) {
    const Pose3 measured =
        (truth[from].Inverse() * truth[to] * ExpSE3(Noise(0.05, 0.01, rng))).Normalized();
    (void)graph.AddConstraint(
        {static_cast<Key>(from), static_cast<Key>(to), measured, information, kind});
  };
  for (int i = 1; i < n; ++i) add(i - 1, i, ConstraintKind::kOdometry);
  for (int i = per_ring; i < n; ++i) add(i - per_ring, i, ConstraintKind::kLoopClosure);
  SphereTeam team;
  team.robots = *consensus::SplitContiguous(graph, robots);
  for (const RobotSubgraph& r : team.robots)
    team.poses.insert(r.inner.poses().begin(), r.inner.poses().end());
  return team;
}

// The current poses of the far ends of `robot`'s separators.
inline std::map<Key, Pose3> NeighbourPoses(const SphereTeam& team, const RobotSubgraph& robot) {
  std::map<Key, Pose3> neighbours;
  for (const PoseConstraint& c : robot.separators) {
    for (Key k : {c.from, c.to}) {
      if (!robot.inner.HasPose(k)) neighbours[k] = team.poses.at(k);
    }
  }
  return neighbours;
}

// MakeSphereTeam(per_ring, per_ring, robots), built once per size so that
// benchmarks build it outside their timing. Not thread-safe.
inline const SphereTeam& CachedSphereTeam(int per_ring, int robots) {
  static std::map<std::pair<int, int>, SphereTeam> teams;
  auto it = teams.find({per_ring, robots});
  if (it == teams.end())
    it = teams.emplace(std::pair(per_ring, robots), MakeSphereTeam(per_ring, per_ring, robots))
             .first;
  return it->second;
}

}  // namespace cmap::benchmarks

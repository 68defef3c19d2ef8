#include "simulation/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>

#include "simulation/odometry.h"

namespace cmap::sim {
namespace {

Scene TiltedPlane(double slope_x) {
  Heightfield h = Heightfield::Flat(-100, -100, 0.5f, 400, 400, 0.2f);
  for (int j = 0; j <= h.cells_y; ++j)
    for (int i = 0; i <= h.cells_x; ++i)
      h.heights_m[h.VertexIndex(i, j)] = float(slope_x * h.VertexX(i));
  return Scene(std::move(h), {});
}

PathOptions Square(double corner_radius) {
  PathOptions o;
  o.speed_mps = 0.5;
  o.corner_radius_m = corner_radius;
  o.turn_rate_deg_s = 90;  // fast enough not to slow the arcs
  o.waypoints_m = {{0, 0}, {20, 0}, {20, 20}, {0, 20}};
  return o;
}

TEST(TimedPath, RoundedCornersShortenThePathByTheKnownAmount) {
  const PathOptions o = Square(2.0);
  const TimedPath path(PathPolyline(o), o);
  // Each 90 degree corner replaces 2r of straight line by a quarter circle.
  const double expected = 60.0 - 2 * (2 * 2.0 - 0.5 * M_PI * 2.0);
  EXPECT_NEAR(path.length_m(), expected, 1e-9);
  EXPECT_NEAR(path.duration_s(), expected / o.speed_mps, 1e-9);
  EXPECT_NEAR((path.At(path.duration_s()).position_m - Eigen::Vector2d(0, 20)).norm(), 0.0, 1e-9);
}

TEST(TimedPath, MotionIsContinuousAtTheSpeedAndTurnRate) {
  const PathOptions o = Square(2.0);
  const TimedPath path(PathPolyline(o), o);
  const double dt = 0.05;
  for (double t = dt; t <= path.duration_s(); t += dt) {
    const PlanarPose a = path.At(t - dt), b = path.At(t);
    EXPECT_LE((b.position_m - a.position_m).norm(), o.speed_mps * dt + 1e-9) << "t " << t;
    EXPECT_LE(std::abs(b.yaw_rad - a.yaw_rad), o.turn_rate_deg_s * M_PI / 180 * dt + 1e-9);
    // The heading follows the direction of travel.
    const Eigen::Vector2d step = b.position_m - a.position_m;
    if (step.norm() > 0.5 * o.speed_mps * dt) {
      EXPECT_GT(step.normalized().dot(Eigen::Vector2d(std::cos(b.yaw_rad), std::sin(b.yaw_rad))),
                0.99);
    }
  }
}

TEST(TimedPath, ReversalIsAPointTurn) {
  PathOptions o;
  o.speed_mps = 1.0;
  o.turn_rate_deg_s = 30;
  o.waypoints_m = {{0, 0}, {10, 0}, {0, 0}};
  const TimedPath path(PathPolyline(o), o);
  EXPECT_NEAR(path.length_m(), 20.0, 1e-9);
  EXPECT_NEAR(path.duration_s(), 20.0 + 180.0 / 30.0, 1e-9);
  EXPECT_NEAR(path.At(13.0).position_m.x(), 10.0, 1e-9);  // turning on the spot
}

TEST(TimedPath, LoopAndLawnmowerHaveTheirShape) {
  PathOptions loop;
  loop.kind = PathKind::kLoop;
  loop.center_m = {5, -5};
  loop.radius_m = 30;
  loop.laps = 2;
  const TimedPath l(PathPolyline(loop), loop);
  EXPECT_NEAR(l.length_m(), 2 * 2 * M_PI * 30, 0.02 * 4 * M_PI * 30);
  for (const auto& p : l.Sample(1.0)) {
    EXPECT_LE((p - loop.center_m).norm(), 30.0 + 1e-9);
    EXPECT_GE((p - loop.center_m).norm(), 29.0);
  }
  PathOptions mow;
  mow.kind = PathKind::kLawnmower;
  mow.rows = 3;
  mow.length_m = 40;
  mow.spacing_m = 8;
  mow.heading_deg = 90;
  const auto poly = PathPolyline(mow);
  ASSERT_EQ(poly.size(), 6u);
  EXPECT_NEAR((poly[1] - poly[0]).norm(), 40, 1e-9);
  EXPECT_NEAR(poly[2].x(), -8, 1e-9);  // rows step to the left of the heading (+y -> -x)
}

TEST(PoseOnTerrain, RollAndPitchComeFromTheSurface) {
  const double slope = 0.2;
  const Scene scene = TiltedPlane(slope);
  ChassisOptions chassis;
  chassis.body_height_m = 0.5;
  for (double yaw : {0.0, M_PI / 2, 2.0}) {
    const Pose3 T = PoseOnTerrain(scene, {{10, 3}, yaw}, chassis);
    const Eigen::Vector3d normal = Eigen::Vector3d(-slope, 0, 1).normalized();
    EXPECT_NEAR(T.R().col(2).dot(normal), 1.0, 1e-6) << "yaw " << yaw;
    EXPECT_NEAR(YawOf(T.rotation), yaw > M_PI ? yaw - 2 * M_PI : yaw, 1e-6);
    const Eigen::Vector3d contact(10, 3, slope * 10);
    EXPECT_LT((T.translation - (contact + 0.5 * normal)).norm(), 1e-4);
  }
  // Driving up the slope along +x pitches the nose up: body x has a positive z component.
  EXPECT_NEAR(PoseOnTerrain(scene, {{0, 0}, 0.0}, chassis).R()(2, 0), std::sin(std::atan(slope)),
              1e-6);
}

TEST(SampleTrajectory, StampsAreAtTheSensorRate) {
  const Scene scene = TiltedPlane(0.0);
  const PathOptions o = Square(2.0);
  const TimedPath path(PathPolyline(o), o);
  const Trajectory t = SampleTrajectory(scene, path, ChassisOptions{}, 10.0, 30.0);
  ASSERT_EQ(t.size(), 301u);
  EXPECT_DOUBLE_EQ(t[123].stamp_s, 12.3);
  const Trajectory full = SampleTrajectory(scene, path, ChassisOptions{}, 10.0, 1e9);
  EXPECT_EQ(full.size(), size_t(std::floor(path.duration_s() * 10.0)) + 1);
}

}  // namespace
}  // namespace cmap::sim

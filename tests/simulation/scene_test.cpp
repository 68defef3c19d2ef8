#include "simulation/scene.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "simulation/random.h"

namespace cmap::sim {
namespace {

Scene FlatScene(float height, std::vector<Solid> solids = {}) {
  Heightfield h = Heightfield::Flat(-50, -50, 0.5f, 200, 200, 0.2f);
  for (auto& z : h.heights_m) z = height;
  return Scene(std::move(h), std::move(solids));
}

Solid Sphere(const Eigen::Vector3f& c, float r) {
  Solid s;
  s.center_m = c;
  s.half_extent_m = Eigen::Vector3f::Constant(r);
  s.albedo = 0.5f;
  return s;
}

TEST(Scene, RayHitsHorizontalPlaneAtItsHeight) {
  const Scene scene = FlatScene(-1.5f);
  Rng rng(3);
  for (int k = 0; k < 1000; ++k) {
    const float elevation = float(rng.Uniform(-1.5, -0.02)), azimuth = float(rng.Uniform(0, 6.28));
    const Eigen::Vector3f d(std::cos(elevation) * std::cos(azimuth),
                            std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
    const Eigen::Vector3f o(float(rng.Uniform(-10, 10)), float(rng.Uniform(-10, 10)), 0.3f);
    RayHit hit;
    const float expected = (o.z() + 1.5f) / -d.z();
    const bool in_range = expected <= 40.0f;
    ASSERT_EQ(scene.CastRay(o, d, 40.0f, &hit), in_range) << "elevation " << elevation;
    if (!in_range) continue;
    EXPECT_NEAR(hit.range_m, expected, 1e-4f * expected);
    EXPECT_NEAR(hit.point_m.z(), -1.5f, 1e-4f);
    EXPECT_NEAR(hit.normal.z(), 1.0f, 1e-6f);
    EXPECT_EQ(hit.solid, -1);
  }
  RayHit hit;
  EXPECT_FALSE(scene.CastRay({0, 0, 0}, Eigen::Vector3f(1, 0, 0.01f).normalized(), 1000, &hit));
}

TEST(Scene, RayHitsTiltedPlaneExactly) {
  // z = 0.2 x: linear heights are represented exactly by the triangles.
  Heightfield h = Heightfield::Flat(-20, -20, 0.5f, 80, 80, 0.2f);
  for (int j = 0; j <= h.cells_y; ++j)
    for (int i = 0; i <= h.cells_x; ++i) h.heights_m[h.VertexIndex(i, j)] = 0.2f * h.VertexX(i);
  const Scene scene(std::move(h), {});
  const Eigen::Vector3f o(-5, 1, 3);
  const Eigen::Vector3f d = Eigen::Vector3f(1, 0.3f, -0.1f).normalized();
  RayHit hit;
  ASSERT_TRUE(scene.CastRay(o, d, 100, &hit));
  // Solve o.z + t d.z = 0.2 (o.x + t d.x).
  const float t = (0.2f * o.x() - o.z()) / (d.z() - 0.2f * d.x());
  EXPECT_NEAR(hit.range_m, t, 1e-4f);
  EXPECT_NEAR(hit.normal.dot(Eigen::Vector3f(-0.2f, 0, 1).normalized()), 1.0f, 1e-6f);
  EXPECT_NEAR(scene.HeightAt(3.3f, 7.1f), 0.66f, 1e-5f);
}

TEST(Scene, RayHitsSphereRockOnItsSurface) {
  const Scene scene = FlatScene(0.0f, {Sphere({10, 0, 0.5f}, 1.0f)});
  RayHit hit;
  ASSERT_TRUE(scene.CastRay({0, 0, 0.5f}, {1, 0, 0}, 100, &hit));
  EXPECT_NEAR(hit.range_m, 9.0f, 1e-5f);
  EXPECT_EQ(hit.solid, 0);
  EXPECT_NEAR(hit.normal.x(), -1.0f, 1e-5f);
  EXPECT_FLOAT_EQ(hit.albedo, 0.5f);
  // Offset by 0.6 m sideways: chord at sqrt(1 - 0.36) = 0.8 before the centre.
  ASSERT_TRUE(scene.CastRay({0, 0.6f, 0.5f}, {1, 0, 0}, 100, &hit));
  EXPECT_NEAR(hit.range_m, 10.0f - 0.8f, 1e-4f);
  // Past the sphere's edge the ray flies on (the ground is below it and it is horizontal).
  EXPECT_FALSE(scene.CastRay({0, 1.01f, 0.5f}, {1, 0, 0}, 100, &hit));
  // A ray from above sees the top of the sphere, not the ground under it.
  ASSERT_TRUE(scene.CastRay({10, 0, 5}, {0, 0, -1}, 100, &hit));
  EXPECT_NEAR(hit.point_m.z(), 1.5f, 1e-5f);
}

TEST(Scene, RayHitsRotatedBoxFace) {
  Solid box;
  box.shape = SolidShape::kBox;
  box.center_m = {5, 5, 0.5f};
  box.half_extent_m = {0.5f, 1.0f, 0.5f};
  box.R_world_solid = Eigen::AngleAxisf(float(M_PI / 4), Eigen::Vector3f::UnitZ()).matrix();
  const Scene scene = FlatScene(0.0f, {box});
  RayHit hit;
  // Along the box's local +x axis the face is 0.5 m from the centre.
  const Eigen::Vector3f axis = box.R_world_solid.col(0);
  ASSERT_TRUE(scene.CastRay(box.center_m - 10 * axis, axis, 100, &hit));
  EXPECT_NEAR(hit.range_m, 9.5f, 1e-4f);
  EXPECT_NEAR(hit.normal.dot(-axis), 1.0f, 1e-5f);
  EXPECT_TRUE(box.Contains(box.center_m + 0.9f * box.R_world_solid.col(1)));
  EXPECT_FALSE(box.Contains(box.center_m + 0.9f * box.R_world_solid.col(0)));
}

// Brute force over every triangle and solid: the accelerated cast must agree on random rays
// over rough terrain with rocks, including rays along grid lines.
TEST(Scene, AgreesWithBruteForceOnRoughTerrain) {
  Rng rng(11);
  Heightfield h = Heightfield::Flat(-8, -6, 0.5f, 32, 24, 0.2f);
  for (auto& z : h.heights_m) z = float(rng.Uniform(-0.5, 0.5));
  std::vector<Solid> rocks;
  for (int k = 0; k < 15; ++k)
    rocks.push_back(Sphere({float(rng.Uniform(-8, 8)), float(rng.Uniform(-6, 6)), 0.2f},
                           float(rng.Uniform(0.1, 1.0))));
  const Scene scene(h, rocks);
  int hits = 0;
  for (int k = 0; k < 1000; ++k) {
    Eigen::Vector3f o(float(rng.Uniform(-7, 7)), float(rng.Uniform(-5, 5)), 2.5f);
    Eigen::Vector3f d(float(rng.Normal()), float(rng.Normal()), float(rng.Uniform(-1, 0.1)));
    if (k % 10 == 0) o.x() = -8 + 0.5f * float(k % 7), d.x() = 0;  // along a grid line
    d.normalize();
    float best = INFINITY;
    for (int j = 0; j < h.cells_y; ++j)
      for (int i = 0; i < h.cells_x; ++i) {
        RayHit cell_hit;
        Heightfield one = Heightfield::Flat(h.VertexX(i), h.VertexY(j), 0.5f, 1, 1, 0.2f);
        one.heights_m = {h.Height(i, j), h.Height(i + 1, j), h.Height(i, j + 1),
                         h.Height(i + 1, j + 1)};
        if (Scene(one, {}).CastRay(o, d, 50, &cell_hit)) best = std::min(best, cell_hit.range_m);
      }
    for (const auto& r : rocks) {
      float t;
      Eigen::Vector3f n;
      if (r.Intersect(o, d, 0, 50, &t, &n)) best = std::min(best, t);
    }
    RayHit hit;
    const bool got = scene.CastRay(o, d, 50, &hit);
    ASSERT_EQ(got, std::isfinite(best)) << "ray " << k;
    if (got) {
      ++hits;
      ASSERT_NEAR(hit.range_m, best, 1e-3f) << "ray " << k;
    }
  }
  EXPECT_GT(hits, 300);  // the rest leave the small grid
}

}  // namespace
}  // namespace cmap::sim

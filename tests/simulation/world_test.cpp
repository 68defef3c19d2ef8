#include "simulation/world.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cmap::sim {
namespace {

WorldOptions SmallWorld() {
  WorldOptions o;
  o.size_m = 120;
  o.rocks.per_100m2 = 20;  // ~2900 rocks: enough for size statistics
  return o;
}

double Diameter(const Solid& s) { return 2.0 * s.half_extent_m.x(); }

TEST(World, IsDeterministicForASeed) {
  const WorldOptions o = SmallWorld();
  const World a = GenerateWorld(o, 5, {}), b = GenerateWorld(o, 5, {}), c = GenerateWorld(o, 6, {});
  EXPECT_EQ(a.scene.terrain().heights_m, b.scene.terrain().heights_m);
  EXPECT_EQ(a.scene.solids().size(), b.scene.solids().size());
  EXPECT_NE(a.scene.terrain().heights_m, c.scene.terrain().heights_m);
}

TEST(World, TerrainIsUnevenWithCraters) {
  const WorldOptions o = SmallWorld();
  const World w = GenerateWorld(o, 5, {});
  const auto& h = w.scene.terrain().heights_m;
  const auto [lo, hi] = std::minmax_element(h.begin(), h.end());
  EXPECT_GT(*hi - *lo, 1.0f);   // hills and craters
  EXPECT_LT(*hi - *lo, 30.0f);  // but no cliffs without a skylight
  EXPECT_EQ(w.num_craters, int(std::lround(o.craters.per_km2 * o.size_m * o.size_m * 1e-6)));
}

// Cumulative N(>d) ~ d^-alpha truncated at max: the share above 2 d_min is known exactly.
TEST(World, RockSizesFollowTheHeavyTailedLaw) {
  const WorldOptions o = SmallWorld();
  const World w = GenerateWorld(o, 9, {});
  int above_min = 0, above_double = 0;
  double largest = 0.0;
  for (int k = 0; k < w.num_rocks; ++k) {
    const double d = Diameter(w.scene.solids()[k]);
    ASSERT_GE(d, o.rocks.min_diameter_m - 1e-6);
    ASSERT_LE(d, o.rocks.max_diameter_m + 1e-6);
    ++above_min;
    above_double += d > 2 * o.rocks.min_diameter_m;
    largest = std::max(largest, d);
  }
  const double a = o.rocks.size_exponent, r = o.rocks.max_diameter_m / o.rocks.min_diameter_m;
  const double expected = (std::pow(2.0, -a) - std::pow(r, -a)) / (1.0 - std::pow(r, -a));
  const double share = double(above_double) / above_min;
  const double sigma = std::sqrt(expected * (1 - expected) / above_min);
  EXPECT_NEAR(share, expected, 4 * sigma) << above_min << " rocks";
  EXPECT_GT(largest, 5 * o.rocks.min_diameter_m);  // a few big ones exist
}

TEST(World, BigRocksStayOffCorridorsAndOutOfTheSkylight) {
  WorldOptions o = SmallWorld();
  o.skylight.enabled = true;
  o.skylight.center_m = {30, 30};
  const Corridor corridor{{{-50, 0}, {50, 0}}, 1.0};
  const World w = GenerateWorld(o, 3, {corridor});
  for (int k = 0; k < w.num_rocks; ++k) {
    const Solid& s = w.scene.solids()[k];
    const double d = Diameter(s);
    if (d > o.rocks.drive_over_diameter_m && std::abs(s.center_m.x()) < 50) {
      EXPECT_GT(std::abs(s.center_m.y()), 1.0 + 0.5 * d) << "rock of " << d << " m on the corridor";
    }
    EXPECT_GT((s.center_m.head<2>().cast<double>() - o.skylight.center_m).norm(),
              o.skylight.radius_m);
  }
  const float pit = w.scene.HeightAt(30, 30), rim = w.scene.HeightAt(30 + 15, 30);
  EXPECT_GT(rim - pit, 0.8 * o.skylight.depth_m);
}

TEST(World, ReferenceBoxRestsOnTheTerrain) {
  const WorldOptions o = SmallWorld();
  const World w = GenerateWorld(o, 4, {});
  ASSERT_GE(w.reference_box_solid, 0);
  const Solid& box = w.scene.solids()[w.reference_box_solid];
  EXPECT_EQ(box.shape, SolidShape::kBox);
  const float cx = box.center_m.x(), cy = box.center_m.y();
  EXPECT_NEAR(cx, o.reference_box.center_m.x(), 1e-5);
  const float bottom = box.center_m.z() - box.half_extent_m.z();
  EXPECT_LE(bottom, w.scene.HeightAt(cx, cy) + 0.01f);  // touching or sunk, never floating
  EXPECT_GT(bottom, w.scene.HeightAt(cx, cy) - 0.5f);
}

TEST(World, InvalidOptionsAreRejectedWithAMessage) {
  WorldOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.rocks.min_diameter_m = 3.0;  // above max_diameter_m
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("world.rocks"), std::string::npos) << error;
  o = WorldOptions();
  o.resolution_m = 0.01;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("resolution_m"), std::string::npos) << error;
}

}  // namespace
}  // namespace cmap::sim

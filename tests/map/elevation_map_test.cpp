#include "map/elevation_map.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "synthetic_maps.h"

namespace cmap::map {
namespace {

using ::cmap::map::testing::GroundPatch;
using ::cmap::map::testing::InFrame;
using ::cmap::map::testing::MakeChunk;
using ::cmap::map::testing::PoseXyzYaw;
using ::testing::StartsWith;

ElevationMap NewMap(ElevationMapOptions options = {}) {
  auto map = ElevationMap::Create(options);
  EXPECT_TRUE(map.ok()) << map.status().ToString();
  return std::move(map).value();
}

Eigen::Matrix3Xf Points(const std::vector<Eigen::Vector3f>& list) {
  Eigen::Matrix3Xf points(3, static_cast<Eigen::Index>(list.size()));
  for (size_t i = 0; i < list.size(); ++i) points.col(i) = list[i];
  return points;
}

// The header's sensor model for a point `beam` away from the sensor, in a
// level keyframe: sigma_r^2 cos^2 + sigma_l^2 sin^2 of the beam's angle to up.
double ExpectedSensorVariance(const Eigen::Vector3d& beam, const ElevationMapOptions& o) {
  const double range = beam.norm();
  const double cos_up = beam.z() / range;
  const double sigma_r = o.range_sigma_m + o.range_sigma_per_m * range;
  const double sigma_l = o.beam_sigma_rad * range;
  return sigma_r * sigma_r * cos_up * cos_up + sigma_l * sigma_l * (1 - cos_up * cos_up);
}

// A keyframe 1 m above ground of height z(x, y) at (x0, y0), seeing the
// 8 m x 8 m around it with a point every 5 cm.
MapChunk TerrainChunk(int index, const Pose3& T_world_keyframe,
                      const cmap::map::testing::HeightFunction& z, double noise_m,
                      std::mt19937* rng) {
  const Eigen::Vector3d& t = T_world_keyframe.translation;
  const Eigen::Matrix3Xf in_world =
      GroundPatch(t.x() + 0.025, t.y() + 0.025, 4.0, 0.05, z, noise_m, rng);
  return MakeChunk(0, index, InFrame(T_world_keyframe, in_world));
}

TEST(ElevationMapOptions, RejectsOutOfRangeValuesByName) {
  ElevationMapOptions options;
  options.mahalanobis_gate = 0.0;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_THAT(why, ::testing::HasSubstr("mahalanobis_gate"));
  EXPECT_FALSE(ElevationMap::Create(options).ok());
}

// Noise drawn from the header's sensor model: sigma_r along each point's beam
// from the keyframe origin, sigma_l across it.
void AddSensorNoise(MapChunk& chunk, const ElevationMapOptions& o, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  for (Eigen::Index i = 0; i < chunk.points_in_keyframe.cols(); ++i) {
    const Eigen::Vector3d p = chunk.points_in_keyframe.col(i).cast<double>();
    const double range = p.norm();
    const Eigen::Vector3d u = p / range;
    const Eigen::Vector3d a = u.unitOrthogonal(), b = u.cross(a);
    const double sigma_r = o.range_sigma_m + o.range_sigma_per_m * range;
    const double sigma_l = o.beam_sigma_rad * range;
    const Eigen::Vector3d noisy = p + sigma_r * n(rng) * u + sigma_l * (n(rng) * a + n(rng) * b);
    chunk.points_in_keyframe.col(i) = noisy.cast<float>();
  }
}

TEST(ElevationMap, FlatGroundComesOutAtItsHeightWithConsistentVariance) {
  std::mt19937 rng(3);
  const ElevationMapOptions options;
  const auto ground = [](double, double) { return 1.25; };
  const Pose3 T = PoseXyzYaw(3, -2, 2.25, 0.4);
  MapChunk chunk = TerrainChunk(1, T, ground, 0.0, nullptr);
  AddSensorNoise(chunk, options, rng);
  ElevationMap map = NewMap(options);
  ASSERT_TRUE(map.AddChunk({&chunk, T, Eigen::Vector3d::Zero(), {}}).ok());
  EXPECT_EQ(
      map.fusion_counts().gated + map.fusion_counts().fused + map.fusion_counts().out_of_range,
      chunk.size());
  // The 4 m x 4 m around the keyframe: 16 points per cell.
  double sum_sq = 0.0, nees = 0.0;
  int cells = 0;
  for (double x = 1.1; x < 4.9; x += 0.2) {
    for (double y = -3.9; y < -0.1; y += 0.2) {
      const auto cell = map.CellAt({x, y});
      ASSERT_TRUE(cell.has_value()) << x << ", " << y;
      // 5 sigma of 16 points' mean; a gated point inflates the cell's variance
      // (the header's disagreement rule), which the NEES check below bounds.
      EXPECT_NEAR(cell->height_m, 1.25, 0.03)
          << x << ", " << y << " variance " << cell->variance_m2;
      EXPECT_GE(cell->count, 12);
      sum_sq += std::pow(cell->height_m - 1.25, 2);
      nees += std::pow(cell->height_m - 1.25, 2) / cell->variance_m2;
      ++cells;
    }
  }
  EXPECT_LT(std::sqrt(sum_sq / cells), 0.006);
  // The cells' variances describe their errors: normalised squared error about 1.
  EXPECT_GT(nees / cells, 0.5);
  EXPECT_LT(nees / cells, 2.0);
}

TEST(ElevationMap, ASlopeComesOutAtItsHeightAtEachCellCentre) {
  const auto slope = [](double x, double y) { return 0.5 + 0.2 * x + 0.1 * y; };
  const Pose3 T = PoseXyzYaw(0, 0, 1.5, 0.0);
  const MapChunk chunk = TerrainChunk(1, T, slope, 0.0, nullptr);
  ElevationMap map = NewMap();
  ASSERT_TRUE(map.AddChunk({&chunk, T, Eigen::Vector3d::Zero(), {}}).ok());
  const ElevationGrid grid = map.ToGrid();
  int checked = 0;
  for (int ix = 2; ix < grid.size_x() - 2; ++ix) {
    for (int iy = 2; iy < grid.size_y() - 2; ++iy) {
      if (!grid.observed(ix, iy)) continue;
      const Eigen::Vector2d c = grid.CellCentre(ix, iy);
      EXPECT_NEAR(grid.height_m(ix, iy), slope(c.x(), c.y()), 0.005) << c.transpose();
      ++checked;
    }
  }
  EXPECT_GT(checked, 30 * 30);
  // Within a 0.2 m cell the slope spans 4.5 cm, near the gate for the
  // steepest-looking pairs: a few points are gated, as in elevation_mapping.
  EXPECT_LT(map.fusion_counts().gated, chunk.size() / 100);
}

TEST(ElevationMap, AMeasurementsVarianceFollowsTheSensorModelAndThePose) {
  ElevationMapOptions options;
  const std::vector<Eigen::Vector3f> points = {{2, 0.1f, -1}, {20, 0.1f, -1}};
  const MapChunk chunk = MakeChunk(0, 1, Points(points));
  ElevationMap map = NewMap(options);
  ASSERT_TRUE(map.AddChunk({&chunk, Pose3::Identity(), Eigen::Vector3d::Zero(), {}}).ok());
  const double near = ExpectedSensorVariance({2, 0.1, -1}, options);
  const double far = ExpectedSensorVariance({20, 0.1, -1}, options);
  EXPECT_NEAR(map.CellAt({2, 0.1})->variance_m2, near, 1e-12);
  EXPECT_NEAR(map.CellAt({20, 0.1})->variance_m2, far, 1e-12);
  EXPECT_GT(far, 10 * near);  // sigma grows with range

  // Pose uncertainty adds sigma_z^2 + sigma_tilt^2 * rho^2 (rho: horizontal distance).
  ElevationMap uncertain = NewMap(options);
  const PoseUncertainty pose{0.01, 1e-4};
  ASSERT_TRUE(uncertain.AddChunk({&chunk, Pose3::Identity(), Eigen::Vector3d::Zero(), pose}).ok());
  EXPECT_NEAR(uncertain.CellAt({20, 0.1})->variance_m2, far + 0.01 + 1e-4 * (400 + 0.01), 1e-9);

  // A sensor 10 m ahead of the keyframe origin: ranges, hence variances, from there.
  ElevationMap from_sensor = NewMap(options);
  ASSERT_TRUE(from_sensor.AddChunk({&chunk, Pose3::Identity(), {10, 0, 0}, {}}).ok());
  EXPECT_NEAR(from_sensor.CellAt({20, 0.1})->variance_m2,
              ExpectedSensorVariance({10, 0.1, -1}, options), 1e-12);
}

TEST(ElevationMap, SkipsAndCountsPointsOutOfTheSensorsRange) {
  ElevationMapOptions options;
  options.max_range_m = 30.0;
  const MapChunk chunk = MakeChunk(0, 1, Points({{0.2f, 0, -0.1f}, {5, 0, -1}, {35, 0, -1}}));
  ElevationMap map = NewMap(options);
  ASSERT_TRUE(map.AddChunk({&chunk, Pose3::Identity(), Eigen::Vector3d::Zero(), {}}).ok());
  EXPECT_EQ(map.fusion_counts().out_of_range, 2);
  EXPECT_EQ(map.num_cells(), 1);
}

// A cell at (1.1, 0.1) observed by `n` points at height `z` from 1 m above.
MapChunk PointsInOneCell(int index, int n, float z) {
  return MakeChunk(0, index, Points(std::vector<Eigen::Vector3f>(n, {1.1f, 0.1f, z})));
}

TEST(ElevationMap, TheGateRejectsASpikeAndCountsIt) {
  ElevationMapOptions options;
  ElevationMap map = NewMap(options);
  const MapChunk ground = PointsInOneCell(1, 20, -1.0f);
  ASSERT_TRUE(map.AddChunk({&ground, Pose3::Identity(), Eigen::Vector3d::Zero(), {}}).ok());
  const ElevationCell before = *map.CellAt({1.1, 0.1});
  const MapChunk spike = PointsInOneCell(2, 1, 0.0f);
  ASSERT_TRUE(map.AddChunk({&spike, Pose3::Identity(), Eigen::Vector3d::Zero(), {}}).ok());
  const ElevationCell after = *map.CellAt({1.1, 0.1});
  EXPECT_EQ(map.fusion_counts().gated, 1);
  EXPECT_EQ(after.height_m, before.height_m);
  EXPECT_EQ(after.count, 20);
  EXPECT_NEAR(after.variance_m2, before.variance_m2 + options.disagreement_variance_gain * 1.0,
              1e-6);
}

TEST(ElevationMap, ACellThatKeepsBeingContradictedFollowsTheNewHeight) {
  ElevationMap map = NewMap();
  const MapChunk ground = PointsInOneCell(1, 50, -1.0f);
  ASSERT_TRUE(map.AddChunk({&ground, Pose3::Identity(), Eigen::Vector3d::Zero(), {}}).ok());
  // The ground rises by 0.3 m (a rock rolled in): one new point at a time.
  int points_until_followed = 0;
  for (int i = 0; i < 50 && map.CellAt({1.1, 0.1})->height_m < -0.75; ++i) {
    const MapChunk raised = PointsInOneCell(2 + i, 1, -0.7f);
    ASSERT_TRUE(map.AddChunk({&raised, Pose3::Identity(), Eigen::Vector3d::Zero(), {}}).ok());
    ++points_until_followed;
  }
  EXPECT_LE(points_until_followed, 8);
  EXPECT_GE(map.fusion_counts().gated, 1);
  EXPECT_GT(map.CellAt({1.1, 0.1})->height_m, -0.75);
}

TEST(ElevationMap, RefusesBadInputWithANamedReasonAndStaysUnchanged) {
  ElevationMap map = NewMap();
  const MapChunk good = PointsInOneCell(1, 5, -1.0f);
  ASSERT_TRUE(map.AddChunk({&good, Pose3::Identity(), Eigen::Vector3d::Zero(), {}}).ok());
  const ElevationCell before = *map.CellAt({1.1, 0.1});

  MapChunk with_nan = PointsInOneCell(2, 5, -0.9f);
  with_nan.points_in_keyframe(0, 3) = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THAT(map.AddChunk({&with_nan, Pose3::Identity(), Eigen::Vector3d::Zero(), {}}).message(),
              StartsWith("non_finite_point:"));
  Pose3 not_unit = Pose3::Identity();
  not_unit.rotation.coeffs() << 0.1, 0.2, 0.3, 0.4;
  const MapChunk other = PointsInOneCell(3, 5, -0.9f);
  EXPECT_THAT(map.AddChunk({&other, not_unit, Eigen::Vector3d::Zero(), {}}).message(),
              StartsWith("invalid_pose:"));
  EXPECT_THAT(
      map.AddChunk({&other, Pose3::Identity(), Eigen::Vector3d::Zero(), PoseUncertainty{-1.0, 0.0}})
          .message(),
      StartsWith("invalid_pose:"));
  EXPECT_THAT(map.AddChunk({nullptr, Pose3::Identity(), Eigen::Vector3d::Zero(), {}}).message(),
              StartsWith("empty:"));
  const std::vector<PlacedChunk> with_bad = {{&other, Pose3::Identity(), {0, 0, 0}, {}},
                                             {&with_nan, Pose3::Identity(), {0, 0, 0}, {}}};
  EXPECT_FALSE(map.Rebuild(with_bad).ok());

  EXPECT_EQ(map.rejections()[MapRejection::kNonFinitePoint], 2);
  EXPECT_EQ(map.rejections()[MapRejection::kInvalidPose], 2);
  EXPECT_EQ(map.rejections()[MapRejection::kEmpty], 1);
  const ElevationCell after = *map.CellAt({1.1, 0.1});
  EXPECT_EQ(after.height_m, before.height_m);
  EXPECT_EQ(after.variance_m2, before.variance_m2);
  EXPECT_EQ(after.count, before.count);
  EXPECT_EQ(map.num_cells(), 1);
}

TEST(ElevationMap, RebuildEqualsFusingTheChunksIntoAFreshMap) {
  std::mt19937 rng(5);
  const auto terrain = [](double x, double y) { return 0.2 * std::sin(x) * std::cos(y / 2); };
  std::vector<MapChunk> chunks;
  std::vector<Pose3> poses;
  for (int k = 0; k < 4; ++k) {
    poses.push_back(PoseXyzYaw(2.0 * k, 0, 1.0, 0.3 * k));
    chunks.push_back(TerrainChunk(k, poses.back(), terrain, 0.02, &rng));
  }
  std::vector<PlacedChunk> placed;
  for (int k = 0; k < 4; ++k) placed.push_back({&chunks[k], poses[k], {0, 0, 0}, {}});
  ElevationMap fresh = NewMap();
  for (const auto& p : placed) ASSERT_TRUE(fresh.AddChunk(p).ok());
  ElevationMap rebuilt = NewMap();
  ASSERT_TRUE(rebuilt.AddChunk(placed[2]).ok());  // stale content, cleared by Rebuild
  ASSERT_TRUE(rebuilt.Rebuild(placed).ok());
  const ElevationGrid a = fresh.ToGrid(), b = rebuilt.ToGrid();
  ASSERT_EQ(a.size_x(), b.size_x());
  ASSERT_EQ(a.size_y(), b.size_y());
  EXPECT_TRUE(a.height_m.cwiseEqual(b.height_m).count() == a.num_observed());
  EXPECT_EQ(a.count, b.count);
  EXPECT_EQ(fresh.fusion_counts().fused, rebuilt.fusion_counts().fused);
}

TEST(ElevationGrid, ToGridCoversTheObservedCellsOnTheMapsLattice) {
  ElevationMap map = NewMap();
  const MapChunk chunk = MakeChunk(0, 1, Points({{1.05f, -0.3f, -1}, {1.9f, 0.5f, -0.5f}}));
  ASSERT_TRUE(map.AddChunk({&chunk, Pose3::Identity(), Eigen::Vector3d::Zero(), {}}).ok());
  const ElevationGrid grid = map.ToGrid("enu");
  EXPECT_EQ(grid.frame, "enu");
  EXPECT_DOUBLE_EQ(grid.x_min_m, 1.0);
  EXPECT_DOUBLE_EQ(grid.y_min_m, -0.4);
  EXPECT_EQ(grid.size_x(), 5);  // x cells 5..9
  EXPECT_EQ(grid.size_y(), 5);  // y cells -2..2
  EXPECT_EQ(grid.num_observed(), 2);
  EXPECT_NEAR(*grid.HeightAt({1.05, -0.3}), -1.0, 1e-6);
  EXPECT_NEAR(*grid.HeightAt({1.95, 0.55}), -0.5, 1e-6);
  EXPECT_FALSE(grid.HeightAt({1.5, 0.0}).has_value());  // inside, unobserved
  EXPECT_FALSE(grid.HeightAt({0.5, 0.0}).has_value());  // outside
  EXPECT_EQ(grid.count(0, 0), 1);
  EXPECT_TRUE(std::isnan(grid.variance_m2(1, 1)));
  EXPECT_EQ(NewMap().ToGrid().size_x(), 0);
}

}  // namespace
}  // namespace cmap::map

#include "map/map_metrics.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "map/voxel_map.h"

namespace cmap::map {
namespace {

using ::testing::HasSubstr;
constexpr double kDeg = M_PI / 180;

// A size_x x size_y grid of `cell` m cells from (x_min, y_min), height z(x, y) at each centre.
ElevationGrid Grid(int size_x, int size_y, double cell, double x_min, double y_min,
                   const std::function<double(double, double)>& z) {
  ElevationGrid g;
  g.cell_size_m = cell;
  g.x_min_m = x_min;
  g.y_min_m = y_min;
  g.height_m.resize(size_x, size_y);
  g.variance_m2.setConstant(size_x, size_y, 1e-4f);
  g.count.setOnes(size_x, size_y);
  for (int ix = 0; ix < size_x; ++ix)
    for (int iy = 0; iy < size_y; ++iy) {
      const Eigen::Vector2d c = g.CellCentre(ix, iy);
      g.height_m(ix, iy) = static_cast<float>(z(c.x(), c.y()));
    }
  return g;
}

double Slope(double x, double y) { return 1.0 + 0.1 * x - 0.05 * y; }

// `g` with its cells outside `keep(ix, iy)` unobserved.
ElevationGrid Only(ElevationGrid g, const std::function<bool(int, int)>& keep) {
  for (int ix = 0; ix < g.size_x(); ++ix)
    for (int iy = 0; iy < g.size_y(); ++iy)
      if (!keep(ix, iy)) g.height_m(ix, iy) = std::numeric_limits<float>::quiet_NaN();
  return g;
}

TEST(CompareElevation, AnOffsetIsTheRmseAndTheMeanError) {
  const ElevationGrid truth = Grid(10, 10, 0.2, 0, 0, Slope);
  const ElevationGrid estimate =
      Grid(10, 10, 0.2, 0, 0, [](double x, double y) { return Slope(x, y) + 0.1; });
  const auto c = CompareElevation(estimate, truth);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_NEAR(c->rmse_m, 0.1, 1e-6);
  EXPECT_NEAR(c->mean_error_m, 0.1, 1e-6);
  EXPECT_NEAR(c->max_abs_error_m, 0.1, 1e-6);
  EXPECT_EQ(c->cells_compared, 100);
  EXPECT_EQ(c->truth_cells, 100);
  EXPECT_DOUBLE_EQ(c->coverage, 1.0);
}

TEST(CompareElevation, SamplesTheEstimateAtTheTruthsCellCentres) {
  // The estimate on a finer lattice, offset so its centres fall on the truth's.
  const ElevationGrid truth = Grid(10, 10, 0.2, 0, 0, Slope);
  const ElevationGrid fine = Grid(30, 30, 0.1, -0.95, -0.95, Slope);
  const auto c = CompareElevation(fine, truth);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_LT(c->rmse_m, 1e-6);
  EXPECT_EQ(c->cells_compared, 100);
}

TEST(CompareElevation, ScoresSeveralMapsOnTheCellsAllOfThemObserve) {
  const ElevationGrid truth = Grid(10, 10, 0.2, 0, 0, Slope);
  const auto offset = [](double d) { return [d](double x, double y) { return Slope(x, y) + d; }; };
  const ElevationGrid a = Grid(10, 10, 0.2, 0, 0, offset(0.1));
  const ElevationGrid b =
      Only(Grid(10, 10, 0.2, 0, 0, offset(0.2)), [](int ix, int) { return ix < 5; });
  const ElevationGrid c =
      Only(Grid(10, 10, 0.2, 0, 0, offset(-0.3)), [](int, int iy) { return iy >= 5; });
  const ElevationGrid* maps[] = {&a, &b, &c};
  const auto r = CompareElevation(maps, truth);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_EQ(r->size(), 3u);
  const double rmse[] = {0.1, 0.2, 0.3}, mean[] = {0.1, 0.2, -0.3}, coverage[] = {1.0, 0.5, 0.5};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ((*r)[i].cells_compared, 25) << i;
    EXPECT_NEAR((*r)[i].rmse_m, rmse[i], 1e-6) << i;
    EXPECT_NEAR((*r)[i].mean_error_m, mean[i], 1e-6) << i;
    EXPECT_DOUBLE_EQ((*r)[i].coverage, coverage[i]) << i;
    EXPECT_DOUBLE_EQ((*r)[i].common_coverage, 0.25) << i;
  }
}

TEST(CompareElevation, AMaskKeepsOnlyItsCells) {
  const ElevationGrid truth = Grid(10, 10, 0.2, 0, 0, Slope);
  const ElevationGrid estimate = Grid(
      10, 10, 0.2, 0, 0, [](double x, double y) { return Slope(x, y) + (x < 1.0 ? 0.0 : 0.5); });
  Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> mask(10, 10);
  mask.setConstant(false);
  mask.topRows(5).setConstant(true);  // ix < 5: x < 1 m
  const auto c = CompareElevation(estimate, truth, &mask);
  ASSERT_TRUE(c.ok()) << c.status().ToString();
  EXPECT_EQ(c->truth_cells, 50);
  EXPECT_LT(c->rmse_m, 1e-6);
}

TEST(CompareElevation, FailsWithoutCommonCellsOrOnBadInput) {
  const ElevationGrid truth = Grid(10, 10, 0.2, 0, 0, Slope);
  const ElevationGrid far_away = Grid(10, 10, 0.2, 50, 50, Slope);
  EXPECT_EQ(CompareElevation(far_away, truth).status().code(), StatusCode::kFailedPrecondition);
  const ElevationGrid left = Only(truth, [](int ix, int) { return ix < 5; });
  const ElevationGrid right = Only(truth, [](int ix, int) { return ix >= 5; });
  const ElevationGrid* disjoint[] = {&left, &right};
  EXPECT_THAT(CompareElevation(disjoint, truth).status().message(), HasSubstr("all 2"));
  EXPECT_EQ(CompareElevation(std::span<const ElevationGrid* const>{}, truth).status().code(),
            StatusCode::kInvalidArgument);
  Eigen::Array<bool, Eigen::Dynamic, Eigen::Dynamic> small(3, 3);
  small.setConstant(true);
  EXPECT_EQ(CompareElevation(truth, truth, &small).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(CompareElevation(truth, ElevationGrid{}).status().code(),
            StatusCode::kFailedPrecondition);
}

// Points on the walls and top of `box` every `spacing` m, plus ground z(x, y)
// around it out to 3.5 m, all with Gaussian noise.
Eigen::Matrix3Xf BoxScene(const Box& box, const std::function<double(double, double)>& ground,
                          double noise_m, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, noise_m);
  std::vector<Eigen::Vector3d> points;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(box.yaw_rad, Eigen::Vector3d::UnitZ()).matrix();
  const Eigen::Vector3d h = box.size_m / 2;
  const double spacing = 0.03;
  const auto add = [&](const Eigen::Vector3d& in_box) {
    const Eigen::Vector3d p = box.centre_in_world + R * in_box;
    points.push_back(p + Eigen::Vector3d(n(rng), n(rng), n(rng)));
  };
  for (double a = -h.x(); a <= h.x(); a += spacing)
    for (double b = -h.y(); b <= h.y(); b += spacing) add({a, b, h.z()});  // top
  for (double z = -h.z(); z <= h.z(); z += spacing) {
    for (double a = -h.x(); a <= h.x(); a += spacing) add({a, -h.y(), z}), add({a, h.y(), z});
    for (double b = -h.y(); b <= h.y(); b += spacing) add({-h.x(), b, z}), add({h.x(), b, z});
  }
  for (double x = -3.5; x <= 3.5; x += 0.05) {
    for (double y = -3.5; y <= 3.5; y += 0.05) {
      const Eigen::Vector3d in_box = R.transpose() * Eigen::Vector3d(x, y, 0);
      if (std::abs(in_box.x()) < h.x() && std::abs(in_box.y()) < h.y()) continue;  // under the box
      const double wx = box.centre_in_world.x() + x, wy = box.centre_in_world.y() + y;
      points.push_back({wx, wy, ground(wx, wy) + n(rng)});
    }
  }
  Eigen::Matrix3Xf out(3, static_cast<Eigen::Index>(points.size()));
  for (size_t i = 0; i < points.size(); ++i) out.col(i) = points[i].cast<float>();
  return out;
}

// A box standing on `ground` at (x, y).
Box StandingBox(double x, double y, double yaw, const Eigen::Vector3d& size,
                const std::function<double(double, double)>& ground) {
  return {Eigen::Vector3d(x, y, ground(x, y) + size.z() / 2), yaw, size};
}

TEST(FitReferenceBox, FitsANoisyBoxOnFlatGround) {
  std::mt19937 rng(11);
  const auto flat = [](double, double) { return 0.5; };
  const Box truth = StandingBox(6.0, 4.0, 30 * kDeg, {1.0, 0.6, 0.4}, flat);
  const Eigen::Matrix3Xf scene = BoxScene(truth, flat, 0.01, rng);
  BoxPrior prior;
  prior.centre_xy_in_world = {6.2, 3.9};  // the prior is approximate
  prior.search_radius_m = 1.0;
  for (const bool known_ground : {true, false}) {
    if (known_ground)
      prior.ground_height_m = 0.5;
    else
      prior.ground_height_m.reset();
    const auto fit = FitReferenceBox(scene, prior);
    ASSERT_TRUE(fit.ok()) << fit.status().ToString();
    const BoxError e = CompareBoxes(fit->box, truth);
    EXPECT_LT(e.max_abs_size_error_m, 0.02) << e.size_error_m.transpose();
    EXPECT_LT(e.yaw_error_rad, 1 * kDeg);
    EXPECT_LT(e.max_corner_error_m, 0.03);
    EXPECT_NEAR(fit->ground_height_m, 0.5, 0.01);
    EXPECT_EQ(fit->ground_points > 0, !known_ground);
  }
}

TEST(FitReferenceBox, FitsASquareBoxOnASlopeWithTheGroundEstimated) {
  std::mt19937 rng(12);
  const auto slope = [](double x, double y) { return 0.1 * x - 0.05 * y; };
  const Box truth = StandingBox(-3.0, 2.0, 70 * kDeg, {1.0, 1.0, 1.0}, slope);
  const Eigen::Matrix3Xf scene = BoxScene(truth, slope, 0.01, rng);
  BoxPrior prior;
  prior.centre_xy_in_world = {-3.1, 2.1};
  prior.search_radius_m = 1.2;
  const auto fit = FitReferenceBox(scene, prior);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  const BoxError e = CompareBoxes(fit->box, truth);
  EXPECT_LT(e.max_abs_size_error_m, 0.03) << e.size_error_m.transpose();
  EXPECT_LT(e.yaw_error_rad, 1 * kDeg);
  EXPECT_LT(e.max_corner_error_m, 0.04);
  EXPECT_NEAR(fit->box.yaw_rad, 70 * kDeg, 1 * kDeg);  // reported in [0, 90) degrees
}

// A mapped box as the lunar_team map holds one: robot 1's dense lidar
// returns (10 per face point, 3 cm range noise along rays from 4 m off the
// face), and robot 2's sparse, noisy returns from 25 m (one per point, 25 cm
// along the ray, as stereo depth noise grows with range^2), both also on
// tilted, rough ground, summed in a 0.1 m VoxelMap.
VoxelCloud LidarAndStereoCloud(const Box& box, const std::function<double(double, double)>& ground,
                               std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(box.yaw_rad, Eigen::Vector3d::UnitZ()).matrix();
  const Eigen::Vector3d h = box.size_m / 2;
  std::vector<Eigen::Vector3d> dense, sparse;
  // One face point with the outward normal of its face (in the box frame).
  const auto add = [&](const Eigen::Vector3d& in_box, const Eigen::Vector3d& normal) {
    const Eigen::Vector3d p = box.centre_in_world + R * in_box;
    const Eigen::Vector3d near_sensor = p + R * (4.0 * normal) + Eigen::Vector3d(0, 0, 0.3);
    const Eigen::Vector3d far_sensor = p + R * (25.0 * normal) + Eigen::Vector3d(0, 0, 1.0);
    for (int k = 0; k < 10; ++k) dense.push_back(p + 0.03 * n(rng) * (p - near_sensor).normalized());
    sparse.push_back(p + 0.25 * n(rng) * (p - far_sensor).normalized());
  };
  const double step = 0.04;
  for (double a = -h.x(); a <= h.x(); a += step)
    for (double b = -h.y(); b <= h.y(); b += step) add({a, b, h.z()}, {0, 0, 1});
  for (double z = -h.z(); z <= h.z(); z += step) {
    for (double a = -h.x(); a <= h.x(); a += step) add({a, -h.y(), z}, {0, -1, 0}), add({a, h.y(), z}, {0, 1, 0});
    for (double b = -h.y(); b <= h.y(); b += step) add({-h.x(), b, z}, {-1, 0, 0}), add({h.x(), b, z}, {1, 0, 0});
  }
  for (double x = -3.0; x <= 3.0; x += 0.05) {
    for (double y = -3.0; y <= 3.0; y += 0.05) {
      const Eigen::Vector3d in_box = R.transpose() * Eigen::Vector3d(x, y, 0);
      if (std::abs(in_box.x()) < h.x() && std::abs(in_box.y()) < h.y()) continue;
      const double wx = box.centre_in_world.x() + x, wy = box.centre_in_world.y() + y;
      dense.push_back({wx, wy, ground(wx, wy) + 0.01 * n(rng)});
      sparse.push_back({wx, wy, ground(wx, wy) + 0.05 * n(rng)});
    }
  }
  VoxelMap voxels = std::move(VoxelMap::Create({})).value();
  int robot = 1;
  for (const auto* points : {&dense, &sparse}) {
    MapChunk chunk;
    chunk.robot = robot;
    chunk.keyframe = MakeKey(robot++, 0);
    chunk.points_in_keyframe.resize(3, static_cast<Eigen::Index>(points->size()));
    for (size_t i = 0; i < points->size(); ++i)
      chunk.points_in_keyframe.col(static_cast<Eigen::Index>(i)) = (*points)[i].cast<float>();
    EXPECT_TRUE(voxels.AddChunk(std::move(chunk), Pose3()).ok());
  }
  return voxels.Cloud();
}

// The lunar_team failure (0.53 m too large at ground-truth poses): in a voxel
// cloud, sparse noisy returns fill as many voxels as dense walls; weighted by
// the points each voxel holds, the fit is within 2 cm per side.
TEST(FitReferenceBox, FitsAVoxelCloudOfDenseAndSparseNoisyReturnsWeightedByCount) {
  std::mt19937 rng(13);
  const auto rough = [](double x, double y) {
    return 0.08 * x - 0.04 * y + 0.03 * std::sin(3 * x) * std::cos(2 * y);
  };
  const Box truth = StandingBox(6.0, 4.0, 30 * kDeg, {1.0, 1.0, 1.0}, rough);
  const VoxelCloud cloud = LidarAndStereoCloud(truth, rough, rng);
  BoxPrior prior;
  prior.centre_xy_in_world = {6.05, 3.95};
  prior.search_radius_m = 0.5 * std::sqrt(2.0) + 0.3;
  BoxFitOptions options;
  options.min_height_above_ground_m = 0.15;  // as cmap map fits it
  const auto fit = FitReferenceBox(cloud.points_in_world, prior, options, cloud.point_count);
  ASSERT_TRUE(fit.ok()) << fit.status().ToString();
  const BoxError e = CompareBoxes(fit->box, truth);
  EXPECT_LT(e.max_abs_size_error_m, 0.02) << e.size_error_m.transpose();
  // Over seeds 13-32: sizes within 1.1 cm, centres 7 mm, yaw 1.55 deg (a
  // square's smallest rectangle is flat in yaw near its best).
  EXPECT_LT(e.yaw_error_rad, 2 * kDeg);
  EXPECT_LT(e.centre_error_m, 0.03);
  // Each voxel counted once, the sparse returns' share of the voxels makes it
  // much too large: what the weights are for.
  const auto unweighted = FitReferenceBox(cloud.points_in_world, prior, options);
  ASSERT_TRUE(unweighted.ok());
  EXPECT_GT(CompareBoxes(unweighted->box, truth).max_abs_size_error_m, 0.1);
  const std::vector<int> too_few(3, 1);
  EXPECT_EQ(FitReferenceBox(cloud.points_in_world, prior, options, too_few).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(FitReferenceBox, FailsWithoutPointsAboveTheGroundOrWithoutGround) {
  BoxPrior prior;
  prior.ground_height_m = 0.0;
  EXPECT_EQ(FitReferenceBox(Eigen::Matrix3Xf(3, 0), prior).status().code(),
            StatusCode::kFailedPrecondition);
  std::mt19937 rng(13);
  const auto flat = [](double, double) { return 0.0; };
  const Box flattened = StandingBox(0, 0, 0, {1.0, 1.0, 0.01}, flat);
  const Eigen::Matrix3Xf ground_only = BoxScene(flattened, flat, 0.005, rng);
  EXPECT_THAT(FitReferenceBox(ground_only, prior).status().message(),
              HasSubstr("points above the ground"));
  prior.ground_height_m.reset();
  const Box box = StandingBox(0, 0, 0, {1.0, 1.0, 1.0}, flat);
  Eigen::Matrix3Xf box_only = BoxScene(box, flat, 0.0, rng);
  const Eigen::Matrix3Xf near = box_only.leftCols(2000);  // the top and walls, no ground ring
  EXPECT_THAT(FitReferenceBox(near, prior).status().message(), HasSubstr("ground points"));
  prior.search_radius_m = 0.0;
  EXPECT_EQ(FitReferenceBox(box_only, prior).status().code(), StatusCode::kInvalidArgument);
}

TEST(CompareBoxes, KnownErrorsOfShiftedGrownAndTurnedBoxes) {
  const Box truth{{1, 2, 0.5}, 0.3, {1.0, 0.6, 1.0}};
  const BoxError same = CompareBoxes(truth, truth);
  EXPECT_NEAR(same.max_corner_error_m, 0.0, 1e-12);

  Box shifted = truth;
  shifted.centre_in_world.x() += 0.03;
  const BoxError s = CompareBoxes(shifted, truth);
  EXPECT_NEAR(s.max_corner_error_m, 0.03, 1e-12);
  EXPECT_NEAR(s.mean_corner_error_m, 0.03, 1e-12);
  EXPECT_NEAR(s.centre_error_m, 0.03, 1e-12);
  EXPECT_NEAR(s.max_abs_size_error_m, 0.0, 1e-12);

  Box grown = truth;
  grown.size_m.x() += 0.02;
  const BoxError g = CompareBoxes(grown, truth);
  EXPECT_NEAR(g.size_error_m.x(), 0.02, 1e-12);
  EXPECT_NEAR(g.max_corner_error_m, 0.01, 1e-12);

  // The same box described a quarter turn on, x and y swapped: no error.
  Box turned = truth;
  turned.yaw_rad = truth.yaw_rad + M_PI / 2;
  std::swap(turned.size_m.x(), turned.size_m.y());
  const BoxError t = CompareBoxes(turned, truth);
  EXPECT_NEAR(t.max_corner_error_m, 0.0, 1e-9);
  EXPECT_NEAR(t.yaw_error_rad, 0.0, 1e-12);
  EXPECT_NEAR(t.max_abs_size_error_m, 0.0, 1e-12);
}

}  // namespace
}  // namespace cmap::map

#include "simulation/groundtruth_elevation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cmap::sim {
namespace {

// A 40 m x 40 m slope z = 0.05 x + 0.02 y on a 0.5 m grid, with a 1 m cube
// standing at (3.05, 4.05) (its sides between cell centres).
Scene SlopeWithBox() {
  Heightfield h = Heightfield::Flat(-20.0f, -20.0f, 0.5f, 80, 80, 0.2f);
  for (int j = 0; j <= h.cells_y; ++j)
    for (int i = 0; i <= h.cells_x; ++i)
      h.heights_m[h.VertexIndex(i, j)] = 0.05f * h.VertexX(i) + 0.02f * h.VertexY(j);
  Solid box;
  box.shape = SolidShape::kBox;
  box.half_extent_m = Eigen::Vector3f::Constant(0.5f);
  box.center_m = Eigen::Vector3f(3.05f, 4.05f, 0.05f * 3.05f + 0.02f * 4.05f + 0.5f);
  return Scene(std::move(h), {box});
}

std::vector<RobotDataset> RobotAt(std::vector<Eigen::Vector2d> xy) {
  RobotDataset r;
  for (const auto& p : xy)
    r.groundtruth.push_back(
        {0.0, Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(p.x(), p.y(), 1.0))});
  return {r};
}

TEST(SampleGroundTruthElevation, IsTheTopSurfaceAtCellCentres) {
  const Scene scene = SlopeWithBox();
  GroundTruthElevationOptions options;
  options.cell_size_m = 0.2;
  options.margin_m = 5.0;
  const map::ElevationGrid grid =
      SampleGroundTruthElevation(scene, RobotAt({{0, 0}, {4, 2}}), options);
  EXPECT_EQ(grid.frame, "world");
  ASSERT_EQ(grid.num_observed(), grid.size_x() * grid.size_y());
  int box_cells = 0;
  for (int iy = 0; iy < grid.size_y(); ++iy) {
    for (int ix = 0; ix < grid.size_x(); ++ix) {
      const Eigen::Vector2d xy = grid.CellCentre(ix, iy);
      const bool on_box = std::abs(xy.x() - 3.05) < 0.5 && std::abs(xy.y() - 4.05) < 0.5;
      box_cells += on_box;
      const double expected = on_box ? scene.solids()[0].center_m.z() + 0.5
                                     : scene.HeightAt(float(xy.x()), float(xy.y()));
      ASSERT_NEAR(grid.height_m(ix, iy), expected, 1e-4) << "cell " << ix << ", " << iy;
      ASSERT_EQ(grid.variance_m2(ix, iy), 0.0f);
    }
  }
  EXPECT_EQ(box_cells, 25);  // 1 m / 0.2 m squared
}

TEST(SampleGroundTruthElevation, CoversTheDrivenAreaPlusMarginOnTheMapLattice) {
  const Scene scene = SlopeWithBox();
  GroundTruthElevationOptions options;
  options.cell_size_m = 0.2;
  options.margin_m = 3.0;
  const map::ElevationGrid grid =
      SampleGroundTruthElevation(scene, RobotAt({{-1.05, 0.3}, {2.9, 5.0}}), options);
  // Edges on multiples of the cell size, so cells match an ElevationMap's.
  EXPECT_NEAR(std::remainder(grid.x_min_m, 0.2), 0.0, 1e-9);
  EXPECT_NEAR(std::remainder(grid.y_min_m, 0.2), 0.0, 1e-9);
  EXPECT_LE(grid.x_min_m, -4.05);
  EXPECT_GT(grid.x_min_m, -4.05 - 0.2);
  EXPECT_GE(grid.x_min_m + grid.size_x() * 0.2, 5.9);
  EXPECT_LE(grid.y_min_m, -2.7);
  EXPECT_GE(grid.y_min_m + grid.size_y() * 0.2, 8.0);
}

TEST(SampleGroundTruthElevation, IsClippedToTheWorld) {
  const Scene scene = SlopeWithBox();
  GroundTruthElevationOptions options;
  options.margin_m = 100.0;
  const map::ElevationGrid grid = SampleGroundTruthElevation(scene, RobotAt({{0, 0}}), options);
  EXPECT_NEAR(grid.x_min_m, -20.0, 1e-9);
  EXPECT_NEAR(grid.y_min_m, -20.0, 1e-9);
  EXPECT_EQ(grid.size_x(), 200);
  EXPECT_EQ(grid.size_y(), 200);
  EXPECT_EQ(grid.num_observed(), 200 * 200);
}

TEST(GroundTruthElevationOptions, RefusesBadValues) {
  std::string why;
  GroundTruthElevationOptions options;
  EXPECT_TRUE(options.IsValid(&why));
  options.cell_size_m = 0.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("cell_size_m"), std::string::npos);
  options = {};
  options.margin_m = -1.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("margin_m"), std::string::npos);
}

}  // namespace
}  // namespace cmap::sim

#include "report/elevation_panels.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "map/map_io.h"
#include "test_paths.h"

namespace cmap::report {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// size x size cells of `cell` m from (x0, y0); height = slope * x + offset at
// each cell centre, NaN in column 0 (unobserved).
map::ElevationGrid Ramp(int size, double cell, double x0, double y0, double slope, double offset) {
  map::ElevationGrid g;
  g.cell_size_m = cell;
  g.x_min_m = x0;
  g.y_min_m = y0;
  g.height_m.resize(size, size);
  g.variance_m2 = Eigen::MatrixXf::Constant(size, size, 0.01f);
  g.count = Eigen::MatrixXi::Ones(size, size);
  for (int ix = 0; ix < size; ++ix) {
    for (int iy = 0; iy < size; ++iy) {
      g.height_m(ix, iy) = ix == 0 ? std::numeric_limits<float>::quiet_NaN()
                                   : static_cast<float>(slope * g.CellCentre(ix, iy).x() + offset);
    }
  }
  return g;
}

TEST(Coarsen, AveragesObservedCellsOfEachBlock) {
  const map::ElevationGrid fine = Ramp(10, 0.5, -2.0, 3.0, 1.0, 0.0);
  const map::ElevationGrid coarse = Coarsen(fine, 4);  // k = ceil(10 / 4) = 3
  EXPECT_DOUBLE_EQ(coarse.cell_size_m, 1.5);
  EXPECT_EQ(coarse.size_x(), 4);
  EXPECT_EQ(coarse.size_y(), 4);
  EXPECT_DOUBLE_EQ(coarse.x_min_m, -2.0);
  EXPECT_DOUBLE_EQ(coarse.y_min_m, 3.0);
  // Block 0 holds columns 0-2; column 0 is unobserved, so its mean is of
  // columns 1 and 2: centres x = -1.25 and -0.75.
  EXPECT_NEAR(coarse.height_m(0, 0), -1.0, 1e-6);
  EXPECT_EQ(coarse.count(0, 0), 6);  // 2 observed columns x 3 rows
  // The last block holds column 9 alone (x = 2.75).
  EXPECT_NEAR(coarse.height_m(3, 3), 2.75, 1e-6);
  EXPECT_EQ(coarse.count(3, 3), 1);
}

TEST(Coarsen, LeavesASmallGridAlone) {
  const map::ElevationGrid fine = Ramp(5, 0.2, 0, 0, 1.0, 0.0);
  const map::ElevationGrid same = Coarsen(fine, 300);
  EXPECT_DOUBLE_EQ(same.cell_size_m, 0.2);
  EXPECT_EQ(same.size_x(), 5);
  EXPECT_FLOAT_EQ(same.height_m(3, 2), fine.height_m(3, 2));
}

TEST(LoadElevationPanels, ScoresTheMapAgainstTheTruthAndNamesWhatIsAbsent) {
  const cmap::testing::ScratchDir scratch("cmap_elevation_panels_test");
  const fs::path& dir = scratch.path();
  fs::create_directories(dir / "map");
  // The map is the truth raised by 0.1 m; the truth is finer and larger.
  ASSERT_TRUE(map::WriteElevationGeoTiff((dir / "map" / "elevation.tif").string(),
                                         Ramp(20, 0.4, 0.0, 0.0, 0.5, 1.1)).ok());
  ASSERT_TRUE(map::WriteElevationGeoTiff((dir / "truth.tif").string(),
                                         Ramp(100, 0.1, -1.0, -1.0, 0.5, 1.0)).ok());
  const ElevationPanels panels =
      LoadElevationPanels((dir / "map").string(), (dir / "truth.tif").string(), 300);
  ASSERT_EQ(panels.layers.size(), 1u);
  const ElevationLayer& layer = panels.layers[0];
  EXPECT_EQ(layer.label, "optimised poses");
  ASSERT_TRUE(layer.error_m.has_value());
  // The map's cell centre and the truth cell holding it differ by at most
  // half a truth cell in x (0.05 m at slope 0.5: 0.025 m of height).
  EXPECT_NEAR(layer.error_rmse_m, 0.1, 0.026);
  EXPECT_EQ(layer.error_cells, 19 * 20);  // column 0 is unobserved
  ASSERT_EQ(panels.notes.size(), 1u);
  EXPECT_THAT(panels.notes[0], HasSubstr("elevation_odometry.tif"));
}

TEST(LoadElevationPanels, WithoutAMapItSaysSo) {
  const ElevationPanels panels = LoadElevationPanels("", "", 300);
  EXPECT_TRUE(panels.layers.empty());
  ASSERT_EQ(panels.notes.size(), 3u);
  EXPECT_THAT(panels.notes[0], HasSubstr("no ground-truth terrain"));
  EXPECT_THAT(panels.notes[1], HasSubstr("absent"));
}

}  // namespace
}  // namespace cmap::report

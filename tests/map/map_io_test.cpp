#include "map/map_io.h"

#include <gdal_priv.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "io/dataset.h"

namespace cmap::map {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

class MapIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("cmap_map_io_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    GDALAllRegister();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  std::filesystem::path dir_;
};

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

VoxelCloud ThreeVoxels() {
  VoxelCloud cloud;
  cloud.points_in_world.resize(3, 3);
  cloud.points_in_world << 1.5f, -2.25f, 100.0f, 0.5f, 0.0f, -3.0f, -1.0f, 0.25f, 2.0f;
  cloud.majority_robot = {0, 1, 12};
  cloud.point_count = {4, 1, 9};
  return cloud;
}

// A 4 x 3 grid west edge 10 m, south edge -5 m, 0.5 m cells; two cells unobserved.
ElevationGrid SmallGrid() {
  ElevationGrid grid;
  grid.cell_size_m = 0.5;
  grid.x_min_m = 10.0;
  grid.y_min_m = -5.0;
  grid.frame = "enu";
  grid.height_m.resize(4, 3);
  grid.variance_m2.resize(4, 3);
  for (int ix = 0; ix < 4; ++ix) {
    for (int iy = 0; iy < 3; ++iy) {
      grid.height_m(ix, iy) = 1.0f + 0.1f * ix + 0.01f * iy;
      grid.variance_m2(ix, iy) = 0.001f * (1 + ix + 4 * iy);
    }
  }
  grid.height_m(0, 0) = grid.variance_m2(0, 0) = kNan;
  grid.height_m(3, 2) = grid.variance_m2(3, 2) = kNan;
  grid.count.setOnes(4, 3);
  return grid;
}

TEST(MapColours, RobotPaletteIsFixedAndTheRampRunsFromPurpleToYellow) {
  EXPECT_EQ(RobotColour(0), (Rgb{31, 119, 180}));
  EXPECT_EQ(RobotColour(11), RobotColour(1));
  EXPECT_EQ(RobotColour(-1), (Rgb{160, 160, 160}));
  EXPECT_EQ(HeightColour(0.0), (Rgb{68, 1, 84}));
  EXPECT_EQ(HeightColour(1.0), (Rgb{253, 231, 37}));
  EXPECT_EQ(HeightColour(0.5), (Rgb{33, 145, 140}));
  EXPECT_EQ(HeightColour(7.0), HeightColour(1.0));
}

TEST_F(MapIoTest, PlyHasTheDocumentedHeaderAndOneRecordPerVoxel) {
  const VoxelCloud cloud = ThreeVoxels();
  ASSERT_TRUE(WriteCloudPly(Path("cloud.ply"), cloud).ok());
  const std::string bytes = ReadBytes(Path("cloud.ply"));
  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment CMAP voxel map, frame world, coloured by "
      "robot\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  ASSERT_THAT(bytes, StartsWith(header));
  ASSERT_EQ(bytes.size(), header.size() + 3 * 15);
  for (int i = 0; i < 3; ++i) {
    const char* record = bytes.data() + header.size() + 15 * i;
    float xyz[3];
    std::memcpy(xyz, record, sizeof(xyz));
    for (int a = 0; a < 3; ++a) EXPECT_EQ(xyz[a], cloud.points_in_world(a, i)) << i;
    const Rgb expected = RobotColour(cloud.majority_robot[i]);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(static_cast<std::uint8_t>(record[12 + c]), expected[c]);
  }
}

TEST_F(MapIoTest, PlyColouredByHeightSpansTheRamp) {
  CloudFileOptions options;
  options.colouring = CloudColouring::kByHeight;
  options.frame = "enu";
  ASSERT_TRUE(WriteCloudPly(Path("height.ply"), ThreeVoxels(), options).ok());
  const std::string bytes = ReadBytes(Path("height.ply"));
  EXPECT_THAT(bytes, HasSubstr("comment CMAP voxel map, frame enu, coloured by height\n"));
  const size_t body = bytes.find("end_header\n") + 11;
  // z = -1 (the lowest) is the ramp's start, z = 2 (the highest) its end.
  EXPECT_EQ(static_cast<std::uint8_t>(bytes[body + 12]), 68);
  EXPECT_EQ(static_cast<std::uint8_t>(bytes[body + 30 + 12]), 253);
}

TEST_F(MapIoTest, PcdReadsBackWithItsPointsAndRobotColours) {
  const VoxelCloud cloud = ThreeVoxels();
  ASSERT_TRUE(WriteCloudPcd(Path("cloud.pcd"), cloud).ok());
  const std::string bytes = ReadBytes(Path("cloud.pcd"));
  EXPECT_THAT(bytes, StartsWith("# .PCD v0.7"));
  EXPECT_THAT(bytes, HasSubstr("FIELDS x y z rgb\n"));
  EXPECT_THAT(bytes, HasSubstr("POINTS 3\n"));
  EXPECT_THAT(bytes, HasSubstr("DATA binary\n"));
  const auto scan = ReadScan(Path("cloud.pcd"));
  ASSERT_TRUE(scan.ok()) << scan.status().ToString();
  EXPECT_EQ(scan->xyz, cloud.points_in_world);
  ASSERT_TRUE(scan->has_rgb());
  for (int i = 0; i < 3; ++i) {
    const Rgb expected = RobotColour(cloud.majority_robot[i]);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(scan->rgb(c, i), expected[c]) << i;
  }
}

TEST_F(MapIoTest, GeoTiffHoldsBothBandsTheGeoTransformAndTheFrameForGdal) {
  const ElevationGrid grid = SmallGrid();
  ASSERT_TRUE(WriteElevationGeoTiff(Path("elevation.tif"), grid).ok());
  GDALDataset* d = static_cast<GDALDataset*>(GDALOpen(Path("elevation.tif").c_str(), GA_ReadOnly));
  ASSERT_NE(d, nullptr);
  EXPECT_STREQ(d->GetDriver()->GetDescription(), "GTiff");
  EXPECT_EQ(d->GetRasterXSize(), 4);
  EXPECT_EQ(d->GetRasterYSize(), 3);
  ASSERT_EQ(d->GetRasterCount(), 2);
  double t[6];
  ASSERT_EQ(d->GetGeoTransform(t), CE_None);
  const double expected[6] = {10.0, 0.5, 0.0, -3.5, 0.0, -0.5};
  for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(t[i], expected[i]) << i;
  EXPECT_STREQ(d->GetMetadataItem("CMAP_FRAME"), "enu");
  for (int band = 1; band <= 2; ++band) {
    GDALRasterBand* b = d->GetRasterBand(band);
    EXPECT_EQ(b->GetRasterDataType(), GDT_Float32);
    int has_nodata = 0;
    EXPECT_TRUE(std::isnan(b->GetNoDataValue(&has_nodata)));
    EXPECT_TRUE(has_nodata);
  }
  EXPECT_STREQ(d->GetRasterBand(1)->GetDescription(), "height_m");
  EXPECT_STREQ(d->GetRasterBand(2)->GetDescription(), "variance_m2");
  // Pixel (col 1, row 0) is the north row: iy = 2.
  float height = 0, variance = 0;
  ASSERT_EQ(d->GetRasterBand(1)->RasterIO(GF_Read, 1, 0, 1, 1, &height, 1, 1, GDT_Float32, 0, 0),
            CE_None);
  ASSERT_EQ(d->GetRasterBand(2)->RasterIO(GF_Read, 1, 0, 1, 1, &variance, 1, 1, GDT_Float32, 0, 0),
            CE_None);
  EXPECT_EQ(height, grid.height_m(1, 2));
  EXPECT_EQ(variance, grid.variance_m2(1, 2));
  GDALClose(d);
}

TEST_F(MapIoTest, GeoTiffRoundTripsThroughTheReader) {
  const ElevationGrid grid = SmallGrid();
  ASSERT_TRUE(WriteElevationGeoTiff(Path("elevation.tif"), grid).ok());
  const auto read = ReadElevationGeoTiff(Path("elevation.tif"));
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_DOUBLE_EQ(read->cell_size_m, 0.5);
  EXPECT_DOUBLE_EQ(read->x_min_m, 10.0);
  EXPECT_DOUBLE_EQ(read->y_min_m, -5.0);
  EXPECT_EQ(read->frame, "enu");
  ASSERT_EQ(read->size_x(), 4);
  ASSERT_EQ(read->size_y(), 3);
  for (int ix = 0; ix < 4; ++ix) {
    for (int iy = 0; iy < 3; ++iy) {
      EXPECT_EQ(read->observed(ix, iy), grid.observed(ix, iy)) << ix << ", " << iy;
      if (!grid.observed(ix, iy)) continue;
      EXPECT_EQ(read->height_m(ix, iy), grid.height_m(ix, iy));
      EXPECT_EQ(read->variance_m2(ix, iy), grid.variance_m2(ix, iy));
    }
  }
  EXPECT_EQ(read->num_observed(), 10);
}

TEST_F(MapIoTest, ReadsAHeightOnlyGeoTiffWithItsOwnNodata) {
  // The simulator's ground truth: one band, nodata -9999.
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  GDALDataset* d = driver->Create(Path("truth.tif").c_str(), 2, 2, 1, GDT_Float32, nullptr);
  double t[6] = {-1.0, 0.25, 0.0, 1.0, 0.0, -0.25};
  d->SetGeoTransform(t);
  d->GetRasterBand(1)->SetNoDataValue(-9999.0);
  float values[4] = {1.0f, -9999.0f, 3.0f, 4.0f};  // rows north to south
  ASSERT_EQ(d->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, 2, 2, values, 2, 2, GDT_Float32, 0, 0),
            CE_None);
  GDALClose(d);
  const auto read = ReadElevationGeoTiff(Path("truth.tif"));
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  EXPECT_EQ(read->frame, "unknown");
  EXPECT_DOUBLE_EQ(read->y_min_m, 0.5);
  EXPECT_EQ(read->height_m(0, 1), 1.0f);  // north-west
  EXPECT_FALSE(read->observed(1, 1));     // north-east: nodata
  EXPECT_EQ(read->height_m(0, 0), 3.0f);  // south-west
  EXPECT_EQ(read->variance_m2(0, 0), 0.0f);
  EXPECT_TRUE(std::isnan(read->variance_m2(1, 1)));
  ASSERT_TRUE(read->HeightAt({-0.9, 0.6}).has_value());
  EXPECT_NEAR(*read->HeightAt({-0.9, 0.6}), 3.0, 1e-6);
  EXPECT_FALSE(read->HeightAt({-0.1, 0.6}).has_value());  // east of the raster
}

TEST_F(MapIoTest, RefusesMissingFilesRotatedRastersAndEmptyGrids) {
  const auto missing = ReadElevationGeoTiff(Path("nothing.tif"));
  EXPECT_EQ(missing.status().code(), StatusCode::kIoError);
  EXPECT_THAT(missing.status().message(), HasSubstr("nothing.tif"));

  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  GDALDataset* d = driver->Create(Path("rotated.tif").c_str(), 2, 2, 1, GDT_Float32, nullptr);
  double t[6] = {0.0, 0.25, 0.1, 1.0, 0.0, -0.25};
  d->SetGeoTransform(t);
  GDALClose(d);
  EXPECT_THAT(ReadElevationGeoTiff(Path("rotated.tif")).status().message(), HasSubstr("rotated"));

  EXPECT_EQ(WriteElevationGeoTiff(Path("empty.tif"), ElevationGrid{}).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(WriteElevationPng(Path("empty.png"), ElevationGrid{}).code(),
            StatusCode::kInvalidArgument);
  EXPECT_EQ(WriteElevationGeoTiff(Path("no/such/dir/e.tif"), SmallGrid()).code(),
            StatusCode::kIoError);
}

TEST_F(MapIoTest, PngPreviewIsShadedAndTransparentWhereUnobserved) {
  ElevationGrid flat = SmallGrid();
  flat.height_m = flat.height_m.array().isFinite().select(2.0f, flat.height_m);
  ASSERT_TRUE(WriteElevationPng(Path("elevation.png"), flat).ok());
  EXPECT_FALSE(std::filesystem::exists(Path("elevation.png.tmp.png")));
  GDALDataset* d = static_cast<GDALDataset*>(GDALOpen(Path("elevation.png").c_str(), GA_ReadOnly));
  ASSERT_NE(d, nullptr);
  EXPECT_STREQ(d->GetDriver()->GetDescription(), "PNG");
  ASSERT_EQ(d->GetRasterCount(), 4);
  EXPECT_EQ(d->GetRasterXSize(), 4);
  EXPECT_EQ(d->GetRasterYSize(), 3);
  std::uint8_t rgba[4][12];
  for (int k = 0; k < 4; ++k)
    ASSERT_EQ(d->GetRasterBand(k + 1)->RasterIO(GF_Read, 0, 0, 4, 3, rgba[k], 4, 3, GDT_Byte, 0, 0),
              CE_None);
  GDALClose(d);
  // Row 2 (south), col 0 is cell (0, 0): unobserved. Row 0, col 3 is (3, 2): unobserved.
  EXPECT_EQ(rgba[3][2 * 4 + 0], 0);
  EXPECT_EQ(rgba[3][0 * 4 + 3], 0);
  // Flat ground: the ramp's start lit at 0.35 + 0.65 sin(45 deg).
  const double shade = 0.35 + 0.65 * std::sqrt(0.5);
  EXPECT_EQ(rgba[3][1 * 4 + 1], 255);
  EXPECT_EQ(rgba[0][1 * 4 + 1], static_cast<std::uint8_t>(68 * shade));
  EXPECT_EQ(rgba[2][1 * 4 + 1], static_cast<std::uint8_t>(84 * shade));
}

}  // namespace
}  // namespace cmap::map

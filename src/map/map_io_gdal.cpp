// The raster half of map_io.h, the only file of src/map that includes GDAL.
#include <cpl_conv.h>
#include <cpl_error.h>
#include <fmt/format.h>
#include <gdal_priv.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <vector>

#include "map/map_io.h"

namespace cmap::map {
namespace {

void RegisterGdalOnce() {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
}

// Keeps GDAL from printing on stderr for the scope; its last message goes
// into our Status instead. GDAL's handler stack is per thread.
class QuietGdal {
 public:
  QuietGdal() {
    CPLPushErrorHandler(CPLQuietErrorHandler);
    CPLErrorReset();
  }
  ~QuietGdal() { CPLPopErrorHandler(); }
  QuietGdal(const QuietGdal&) = delete;
  QuietGdal& operator=(const QuietGdal&) = delete;
};

Status GdalError(const std::string& what, const std::string& path) {
  return IoError(fmt::format("{} {}: {}", what, path, CPLGetLastErrorMsg()));
}

struct DatasetCloser {
  void operator()(GDALDataset* d) const { GDALClose(d); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

Status CheckGrid(const ElevationGrid& grid) {
  if (grid.size_x() == 0 || grid.size_y() == 0) return InvalidArgument("empty elevation grid");
  if (!(grid.cell_size_m > 0.0)) return InvalidArgument("cell_size_m must be > 0");
  if (grid.variance_m2.rows() != grid.size_x() || grid.variance_m2.cols() != grid.size_y())
    return InvalidArgument("variance_m2 and height_m differ in size");
  return Status::Ok();
}

// `m` (ix, iy) as north-up rows: row r holds iy = size_y - 1 - r.
std::vector<float> NorthUpRows(const Eigen::MatrixXf& m) {
  const int nx = static_cast<int>(m.rows()), ny = static_cast<int>(m.cols());
  std::vector<float> rows(static_cast<size_t>(nx) * ny);
  for (int r = 0; r < ny; ++r)
    for (int c = 0; c < nx; ++c) rows[static_cast<size_t>(r) * nx + c] = m(c, ny - 1 - r);
  return rows;
}

Status WriteBand(GDALDataset& d, int band, const Eigen::MatrixXf& values, const char* name) {
  GDALRasterBand* b = d.GetRasterBand(band);
  b->SetDescription(name);
  b->SetNoDataValue(std::numeric_limits<double>::quiet_NaN());
  std::vector<float> rows = NorthUpRows(values);
  const int nx = static_cast<int>(values.rows()), ny = static_cast<int>(values.cols());
  if (b->RasterIO(GF_Write, 0, 0, nx, ny, rows.data(), nx, ny, GDT_Float32, 0, 0) != CE_None)
    return IoError(fmt::format("writing band {}: {}", name, CPLGetLastErrorMsg()));
  return Status::Ok();
}

void SetGeoreferencing(GDALDataset& d, const ElevationGrid& grid) {
  double transform[6] = {grid.x_min_m, grid.cell_size_m,
                         0.0,          grid.y_min_m + grid.size_y() * grid.cell_size_m,
                         0.0,          -grid.cell_size_m};
  d.SetGeoTransform(transform);
  d.SetMetadataItem("CMAP_FRAME", grid.frame.c_str());
  d.SetMetadataItem("CMAP_CELL_SIZE_M", fmt::format("{}", grid.cell_size_m).c_str());
}

// Replaces `path` by `temporary` (written completely), or removes the latter.
Status Commit(const std::string& temporary, const std::string& path) {
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (!error) return Status::Ok();
  std::filesystem::remove(temporary, error);
  return IoError(fmt::format("renaming {} to {}", temporary, path));
}

// Horn's hillshade in [0, 1] at (ix, iy), sun from azimuth 315 deg, altitude
// 45 deg; unobserved neighbours take the centre's height.
double Hillshade(const ElevationGrid& g, int ix, int iy) {
  const auto h = [&](int dx, int dy) {
    const int x = std::clamp(ix + dx, 0, g.size_x() - 1),
              y = std::clamp(iy + dy, 0, g.size_y() - 1);
    return g.observed(x, y) ? g.height_m(x, y) : g.height_m(ix, iy);
  };
  const double dzdx = ((h(1, 1) + 2 * h(1, 0) + h(1, -1)) - (h(-1, 1) + 2 * h(-1, 0) + h(-1, -1))) /
                      (8 * g.cell_size_m);
  const double dzdy = ((h(1, 1) + 2 * h(0, 1) + h(-1, 1)) - (h(1, -1) + 2 * h(0, -1) + h(-1, -1))) /
                      (8 * g.cell_size_m);
  const Eigen::Vector3d normal = Eigen::Vector3d(-dzdx, -dzdy, 1.0).normalized();
  const double c = std::cos(M_PI / 4);
  const Eigen::Vector3d sun(-c * c, c * c, c);  // east, north, up
  return std::max(0.0, normal.dot(sun));
}

// The preview's four bands (R, G, B, A), north-up rows.
std::array<std::vector<std::uint8_t>, 4> PreviewBands(const ElevationGrid& g) {
  const int nx = g.size_x(), ny = g.size_y();
  float lo = std::numeric_limits<float>::max(), hi = -lo;
  for (int ix = 0; ix < nx; ++ix)
    for (int iy = 0; iy < ny; ++iy)
      if (g.observed(ix, iy))
        lo = std::min(lo, g.height_m(ix, iy)), hi = std::max(hi, g.height_m(ix, iy));
  std::array<std::vector<std::uint8_t>, 4> bands;
  for (auto& b : bands) b.assign(static_cast<size_t>(nx) * ny, 0);
  for (int r = 0; r < ny; ++r) {
    for (int c = 0; c < nx; ++c) {
      const int iy = ny - 1 - r;
      if (!g.observed(c, iy)) continue;
      const Rgb colour = HeightColour((g.height_m(c, iy) - lo) / std::max(hi - lo, 1e-6f));
      const double shade = 0.35 + 0.65 * Hillshade(g, c, iy);
      const size_t i = static_cast<size_t>(r) * nx + c;
      for (int k = 0; k < 3; ++k) bands[k][i] = static_cast<std::uint8_t>(colour[k] * shade);
      bands[3][i] = 255;
    }
  }
  return bands;
}

}  // namespace

Status WriteElevationGeoTiff(const std::string& path, const ElevationGrid& grid) {
  CMAP_RETURN_IF_ERROR(CheckGrid(grid));
  RegisterGdalOnce();
  QuietGdal quiet;
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
  if (!driver) return IoError("GDAL has no GTiff driver");
  const std::string temporary = path + ".tmp.tif";
  char** options = CSLSetNameValue(nullptr, "COMPRESS", "DEFLATE");
  DatasetPtr d(
      driver->Create(temporary.c_str(), grid.size_x(), grid.size_y(), 2, GDT_Float32, options));
  CSLDestroy(options);
  if (!d) return GdalError("creating", temporary);
  SetGeoreferencing(*d, grid);
  Status s = WriteBand(*d, 1, grid.height_m, "height_m");
  if (s.ok()) s = WriteBand(*d, 2, grid.variance_m2, "variance_m2");
  d.reset();  // flushes and closes
  if (!s.ok() || CPLGetLastErrorType() == CE_Failure) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    return s.ok() ? GdalError("writing", temporary) : s;
  }
  return Commit(temporary, path);
}

Status WriteElevationPng(const std::string& path, const ElevationGrid& grid) {
  CMAP_RETURN_IF_ERROR(CheckGrid(grid));
  RegisterGdalOnce();
  QuietGdal quiet;
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  GDALDriver* png = GetGDALDriverManager()->GetDriverByName("PNG");
  if (!mem || !png) return IoError("GDAL has no MEM or PNG driver");
  DatasetPtr image(mem->Create("", grid.size_x(), grid.size_y(), 4, GDT_Byte, nullptr));
  if (!image) return GdalError("creating the in-memory preview for", path);
  auto bands = PreviewBands(grid);
  for (int k = 0; k < 4; ++k) {
    if (image->GetRasterBand(k + 1)->RasterIO(GF_Write, 0, 0, grid.size_x(), grid.size_y(),
                                              bands[k].data(), grid.size_x(), grid.size_y(),
                                              GDT_Byte, 0, 0) != CE_None)
      return GdalError("filling the preview for", path);
  }
  image->GetRasterBand(4)->SetColorInterpretation(GCI_AlphaBand);
  const std::string temporary = path + ".tmp.png";
  DatasetPtr out(png->CreateCopy(temporary.c_str(), image.get(), FALSE, nullptr, nullptr, nullptr));
  if (!out) return GdalError("writing", temporary);
  out.reset();
  std::error_code ignored;
  std::filesystem::remove(temporary + ".aux.xml", ignored);  // PNG cannot hold all metadata
  return Commit(temporary, path);
}

StatusOr<ElevationGrid> ReadElevationGeoTiff(const std::string& path) {
  RegisterGdalOnce();
  QuietGdal quiet;
  DatasetPtr d(static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly)));
  if (!d) return GdalError("opening", path);
  double t[6];
  if (d->GetRasterCount() < 1 || d->GetGeoTransform(t) != CE_None)
    return InvalidArgument(fmt::format("{}: no raster band or no GeoTransform", path));
  if (t[2] != 0.0 || t[4] != 0.0 || !(t[1] > 0.0) || std::abs(t[1] + t[5]) > 1e-9 * t[1])
    return InvalidArgument(
        fmt::format("{}: a rotated, south-up or non-square raster (GeoTransform {} {} {} {} {} {})",
                    path, t[0], t[1], t[2], t[3], t[4], t[5]));
  const int nx = d->GetRasterXSize(), ny = d->GetRasterYSize();
  ElevationGrid grid;
  grid.cell_size_m = t[1];
  grid.x_min_m = t[0];
  grid.y_min_m = t[3] - ny * t[1];
  const char* frame = d->GetMetadataItem("CMAP_FRAME");
  grid.frame = frame ? frame : "unknown";
  const float nan = std::numeric_limits<float>::quiet_NaN();
  grid.height_m.setConstant(nx, ny, nan);
  grid.variance_m2.setConstant(nx, ny, nan);
  grid.count.setZero(nx, ny);
  for (int band = 1; band <= std::min(2, d->GetRasterCount()); ++band) {
    GDALRasterBand* b = d->GetRasterBand(band);
    std::vector<float> rows(static_cast<size_t>(nx) * ny);
    if (b->RasterIO(GF_Read, 0, 0, nx, ny, rows.data(), nx, ny, GDT_Float32, 0, 0) != CE_None)
      return GdalError(fmt::format("reading band {} of", band), path);
    int has_nodata = 0;
    const double nodata = b->GetNoDataValue(&has_nodata);
    Eigen::MatrixXf& target = band == 1 ? grid.height_m : grid.variance_m2;
    for (int r = 0; r < ny; ++r) {
      for (int c = 0; c < nx; ++c) {
        const float v = rows[static_cast<size_t>(r) * nx + c];
        const bool missing = !std::isfinite(v) || (has_nodata && v == static_cast<float>(nodata));
        target(c, ny - 1 - r) = missing ? nan : v;
      }
    }
  }
  if (d->GetRasterCount() < 2)
    grid.variance_m2 = grid.height_m.array().isFinite().select(0.0f, grid.variance_m2);
  return grid;
}

}  // namespace cmap::map

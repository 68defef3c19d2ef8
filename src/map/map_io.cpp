// The point-cloud half of map_io.h: colours, PLY, PCD. The rasters are in
// map_io_gdal.cpp.
#include "map/map_io.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstring>

#include "io/dataset.h"
#include "io/trajectory_io.h"

namespace cmap::map {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the PLY writer copies float bytes as they are: a little-endian host");

constexpr std::array<Rgb, 10> kRobotPalette = {{{31, 119, 180},
                                                {255, 127, 14},
                                                {44, 160, 44},
                                                {214, 39, 40},
                                                {148, 103, 189},
                                                {140, 86, 75},
                                                {227, 119, 194},
                                                {127, 127, 127},
                                                {188, 189, 34},
                                                {23, 190, 207}}};
constexpr std::array<Rgb, 5> kViridisStops = {
    {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}}};

std::string PlyHeader(int vertices, const CloudFileOptions& options) {
  return fmt::format(
      "ply\nformat binary_little_endian 1.0\ncomment CMAP voxel map, frame {}, coloured by {}\n"
      "element vertex {}\nproperty float x\nproperty float y\nproperty float z\n"
      "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n",
      options.frame, options.colouring == CloudColouring::kByRobot ? "robot" : "height", vertices);
}

}  // namespace

Rgb RobotColour(RobotId robot) {
  if (robot < 0) return {160, 160, 160};
  return kRobotPalette[static_cast<size_t>(robot) % kRobotPalette.size()];
}

Rgb HeightColour(double t) {
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
  const double scaled = t * (kViridisStops.size() - 1);
  const size_t i = std::min(static_cast<size_t>(scaled), kViridisStops.size() - 2);
  const double f = scaled - static_cast<double>(i);
  Rgb out;
  for (int c = 0; c < 3; ++c) {
    out[c] = static_cast<std::uint8_t>(
        std::lround((1 - f) * kViridisStops[i][c] + f * kViridisStops[i + 1][c]));
  }
  return out;
}

Eigen::Matrix<std::uint8_t, 3, Eigen::Dynamic> CloudColours(const VoxelCloud& cloud,
                                                            CloudColouring colouring) {
  Eigen::Matrix<std::uint8_t, 3, Eigen::Dynamic> rgb(3, cloud.size());
  float z_min = 0.0f, z_range = 1.0f;
  if (cloud.size() > 0) {
    z_min = cloud.points_in_world.row(2).minCoeff();
    z_range = std::max(cloud.points_in_world.row(2).maxCoeff() - z_min, 1e-6f);
  }
  for (int i = 0; i < cloud.size(); ++i) {
    const Rgb c = colouring == CloudColouring::kByRobot
                      ? RobotColour(cloud.majority_robot[i])
                      : HeightColour((cloud.points_in_world(2, i) - z_min) / z_range);
    rgb.col(i) << c[0], c[1], c[2];
  }
  return rgb;
}

Status WriteCloudPly(const std::string& path, const VoxelCloud& cloud,
                     const CloudFileOptions& options) {
  const auto rgb = CloudColours(cloud, options.colouring);
  std::string bytes = PlyHeader(cloud.size(), options);
  const size_t header_size = bytes.size();
  constexpr size_t kRecord = 3 * sizeof(float) + 3;
  bytes.resize(header_size + kRecord * static_cast<size_t>(cloud.size()));
  char* out = bytes.data() + header_size;
  for (int i = 0; i < cloud.size(); ++i, out += kRecord) {
    std::memcpy(out, cloud.points_in_world.col(i).data(), 3 * sizeof(float));
    std::memcpy(out + 3 * sizeof(float), rgb.col(i).data(), 3);
  }
  return WriteFileAtomically(path, bytes);
}

Status WriteCloudPcd(const std::string& path, const VoxelCloud& cloud,
                     const CloudFileOptions& options) {
  ScanCloud scan;
  scan.xyz = cloud.points_in_world;
  scan.rgb = CloudColours(cloud, options.colouring);
  return WriteScan(path, scan);
}

}  // namespace cmap::map

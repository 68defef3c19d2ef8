// Files of the team map (issue 13): the voxel cloud as PLY and PCD, the
// elevation map as GeoTIFF with a shaded PNG preview, and a GeoTIFF height
// grid read back (the simulator's ground-truth terrain uses the same
// conventions).
//
// Conventions of every raster written and read here: north-up, square cells;
// pixel (col, row) covers world x in [x0 + col c, x0 + (col + 1) c) and
// y in (y_top - (row + 1) c, y_top - row c], so row 0 is the northernmost
// ElevationGrid row (iy = size_y - 1). The GeoTransform is
// (x0, c, 0, y_top, 0, -c) in the map's world frame (ENU in a team, metres);
// no spatial reference system is set (the frame is local), its name is the
// dataset metadata item CMAP_FRAME. Band 1 "height_m" and band 2
// "variance_m2" are Float32 with NaN as nodata for unobserved cells.
//
// Every function is a pure function of its arguments plus the file system;
// thread-safe for distinct paths (GDAL's drivers are registered once, on first
// use). Writers replace `path` atomically (a temporary file in the same
// directory, renamed). Failures are values: IO_ERROR naming the path (with
// GDAL's message), INVALID_ARGUMENT for inputs the format cannot hold.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>

#include "common/status.h"
#include "map/elevation_map.h"
#include "map/voxel_map.h"

namespace cmap::map {

using Rgb = std::array<std::uint8_t, 3>;

// A fixed palette of 10 colours (Tableau 10), robot r gets colour r mod 10;
// a negative id (no robot) is grey.
Rgb RobotColour(RobotId robot);
// A perceptually ordered ramp (viridis' five stops, linear between them) for
// t in [0, 1]: dark purple (low) to yellow (high); t is clamped.
Rgb HeightColour(double t);

enum class CloudColouring { kByRobot, kByHeight };

struct CloudFileOptions {
  CloudColouring colouring = CloudColouring::kByRobot;
  std::string frame = "world";  // named in the PLY comment
};

// One colour per voxel: its majority robot's, or its height's between the
// cloud's lowest and highest z.
Eigen::Matrix<std::uint8_t, 3, Eigen::Dynamic> CloudColours(const VoxelCloud& cloud,
                                                            CloudColouring colouring);

// binary_little_endian 1.0 PLY: element vertex with float x y z and uchar red
// green blue, one per voxel centroid, in cloud order.
Status WriteCloudPly(const std::string& path, const VoxelCloud& cloud,
                     const CloudFileOptions& options = {});
// Binary PCD v0.7, fields x y z rgb (rgb packed 0x00RRGGBB, TYPE U), as the
// dataset's scans (io/dataset.h WriteScan); PCL reads it as PointXYZRGB.
Status WriteCloudPcd(const std::string& path, const VoxelCloud& cloud,
                     const CloudFileOptions& options = {});

// GeoTIFF (deflate-compressed) with the two bands and the metadata above, plus
// CMAP_CELL_SIZE_M. Fails with INVALID_ARGUMENT on an empty (0 x 0) grid or
// a non-positive cell size.
Status WriteElevationGeoTiff(const std::string& path, const ElevationGrid& grid);

// An RGBA PNG preview, one pixel per cell, north up: the height ramp between
// the grid's lowest and highest observed height, darkened by a hillshade
// (Horn's gradient, sun from the north-west at 45 degrees); unobserved cells
// transparent. Built in GDAL's MEM driver and copied to PNG (CreateCopy).
// Fails as WriteElevationGeoTiff does.
Status WriteElevationPng(const std::string& path, const ElevationGrid& grid);

// Reads band 1 as height and band 2, when present, as variance (else 0 where
// the height is observed); nodata and non-finite values become NaN (not
// observed). count is all 0; frame is CMAP_FRAME, or "unknown". Fails with
// IO_ERROR when GDAL cannot open the file, INVALID_ARGUMENT when the raster is
// rotated, south-up or has non-square cells.
StatusOr<ElevationGrid> ReadElevationGeoTiff(const std::string& path);

}  // namespace cmap::map

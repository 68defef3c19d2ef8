// The global cloud for the report's 3-D view: map/cloud.ply (map/map_io.h
// writes it: binary_little_endian 1.0, element vertex with float x y z and
// uchar red green blue) read back with every k-th point kept, k the smallest
// integer that leaves at most max_points, so the page stays a few MB
// whatever the map's size.
// Pure function plus the file system; thread-safe.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "common/status.h"

namespace cmap::report {

struct CloudSample {
  Eigen::Matrix3Xf xyz_in_world;                   // metres, the map's frame
  Eigen::Matrix<std::uint8_t, 3, Eigen::Dynamic> rgb;  // one column per point
  std::size_t total_points = 0;                    // in the file
};

// Reads binary little-endian PLY whose first element is `vertex` with float
// properties x y z and uchar red green blue (in any order, other scalar
// properties skipped). kIoError when the file cannot be read; kInvalidArgument
// naming the file for another format, a missing property, a list property in
// the vertex element, or a file shorter than its header says. Requires
// max_points >= 1 (checked).
StatusOr<CloudSample> ReadCloudSample(const std::string& ply_path, std::size_t max_points);

}  // namespace cmap::report

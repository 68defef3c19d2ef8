// Reading point clouds from files into matching's plain PointCloud.
//
// PCD (ASCII, binary, binary_compressed) via PCL: fields x y z, plus rgb or
// rgba when present (then the cloud has colours); other fields are ignored.
// Text (.csv, .txt, .xyz): one point per line, the first three numbers are x
// y z, separated by commas and/or whitespace; a first line that does not
// parse as numbers is taken as a header (libpointmatcher's car_cloud400.csv
// has one, car_cloud401.csv does not).
//
// Errors: NOT_FOUND for a missing file; INVALID_ARGUMENT naming the file (and
// the 1-based line for text) for malformed content, including a PCD header
// without FIELDS, SIZE, TYPE, WIDTH, POINTS or DATA (on which PCL's reader
// would crash); nothing half-read is returned. Non-finite points are kept: the filter stage drops
// them.
#pragma once

#include <string>

#include "common/status.h"
#include "matching/types.h"

namespace cmap::matching {

// Dispatches on the extension: ".pcd" or text.
StatusOr<PointCloud> ReadPointCloud(const std::string& path);
StatusOr<PointCloud> ReadPcd(const std::string& path);
StatusOr<PointCloud> ReadXyzText(const std::string& path);

}  // namespace cmap::matching

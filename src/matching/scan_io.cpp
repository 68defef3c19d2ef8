// PCL translation unit: PCD reading.
#include "matching/scan_io.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace cmap::matching {
namespace {

bool HasField(const pcl::PCLPointCloud2& blob, const std::string& name) {
  return std::any_of(blob.fields.begin(), blob.fields.end(),
                     [&](const pcl::PCLPointField& f) { return f.name == name; });
}

// Up to three numbers from a text line; false when the line has fewer.
bool ParseXyz(std::string line, Eigen::Vector3f* p) {
  std::replace(line.begin(), line.end(), ',', ' ');
  std::istringstream in(line);
  double x = 0.0, y = 0.0, z = 0.0;
  if (!(in >> x >> y >> z)) return false;
  *p = Eigen::Vector3d(x, y, z).cast<float>();
  return true;
}

// PCL's PCDReader dereferences missing header entries (a text file that is
// not a PCD crashes it), so the header is checked here first.
Status CheckPcdHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound("cannot open point cloud file: " + path);
  std::set<std::string> seen;
  std::string line;
  for (int i = 0; i < 64 && std::getline(in, line); ++i) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    seen.insert(key);
    if (key == "DATA") break;
  }
  for (const char* key : {"FIELDS", "SIZE", "TYPE", "WIDTH", "POINTS", "DATA"}) {
    if (seen.count(key) == 0) return InvalidArgument(path + ": not a PCD file (no " + key + ")");
  }
  return Status::Ok();
}

bool IsBlank(const std::string& line) {
  return std::all_of(line.begin(), line.end(), [](unsigned char c) { return std::isspace(c); });
}

}  // namespace

StatusOr<PointCloud> ReadPcd(const std::string& path) {
  if (!std::filesystem::exists(path)) return NotFound("no such point cloud file: " + path);
  CMAP_RETURN_IF_ERROR(CheckPcdHeader(path));
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  if (reader.read(path, blob) < 0) return InvalidArgument(path + ": unreadable PCD file");
  if (!HasField(blob, "x") || !HasField(blob, "y") || !HasField(blob, "z")) {
    return InvalidArgument(path + ": PCD without x y z fields");
  }
  PointCloud cloud;
  if (HasField(blob, "rgb") || HasField(blob, "rgba")) {
    pcl::PointCloud<pcl::PointXYZRGB> pcl_cloud;
    pcl::fromPCLPointCloud2(blob, pcl_cloud);
    for (const pcl::PointXYZRGB& p : pcl_cloud) {
      cloud.points.push_back(p.getVector3fMap());
      cloud.colors.push_back({p.r, p.g, p.b});
    }
  } else {
    pcl::PointCloud<pcl::PointXYZ> pcl_cloud;
    pcl::fromPCLPointCloud2(blob, pcl_cloud);
    for (const pcl::PointXYZ& p : pcl_cloud) cloud.points.push_back(p.getVector3fMap());
  }
  return cloud;
}

StatusOr<PointCloud> ReadXyzText(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFound("cannot open point cloud file: " + path);
  PointCloud cloud;
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (IsBlank(line) || line[0] == '#') continue;
    Eigen::Vector3f p;
    if (ParseXyz(line, &p)) {
      cloud.points.push_back(p);
    } else if (!cloud.points.empty() || line_number > 1) {
      return InvalidArgument(path + ":" + std::to_string(line_number) +
                             ": expected at least three numbers x y z");
    }
  }
  if (in.bad()) return IoError("error while reading " + path);
  return cloud;
}

StatusOr<PointCloud> ReadPointCloud(const std::string& path) {
  const std::string extension = std::filesystem::path(path).extension().string();
  if (extension == ".pcd") return ReadPcd(path);
  return ReadXyzText(path);
}

}  // namespace cmap::matching

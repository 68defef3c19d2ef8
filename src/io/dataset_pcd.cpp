// Scan files of the dataset format: binary PCD v0.7.
//
// Written by hand rather than through PCL's pcd_io, on purpose: the format we emit is an
// 11-line ASCII header plus packed little-endian float32 records, the reader must stay usable
// by cmap-peer playback and tests without linking PCL (cmap_io and cmap_dataset stay PCL-free,
// and PCL translation units cost ~20 s and ~1.1 GB each on the shared 2-core build machine),
// and writing ~9,000 scans per lunar_team run must not go through a pcl::PointCloud copy.
// The header has the layout pcl::io::savePCDFileBinary emits; rgb is TYPE U (packed
// 0x00RRGGBB) as in PCL's own colored test clouds, and PCL copies field bytes by name, so
// pcl::io::loadPCDFile reads these files into PointXYZ / PointXYZRGB.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "io/dataset.h"

namespace cmap {
namespace {

// The layout of one PCD field within a point record.
struct PcdField {
  std::string name;
  int size = 4;
  char type = 'F';
  int count = 1;
  int offset = 0;
};

struct PcdHeader {
  std::vector<PcdField> fields;
  int64_t points = -1;
  std::string data;
  size_t data_offset = 0;  // byte offset of the first record in the file
  int point_size = 0;
};

const PcdField* FindField(const PcdHeader& h, const std::string& name) {
  for (const auto& f : h.fields)
    if (f.name == name) return &f;
  return nullptr;
}

uint32_t PackRgb(uint8_t r, uint8_t g, uint8_t b) {
  return (uint32_t{r} << 16) | (uint32_t{g} << 8) | uint32_t{b};
}

// Field sizes and counts a record may have: PCD's scalar sizes, and a count bound far above any
// real descriptor (PCL's largest, the 1980-bin ESF, has COUNT 640) that keeps sums in range.
constexpr int kMaxFieldCount = 1 << 16;
bool ValidFieldSize(int size) { return size == 1 || size == 2 || size == 4 || size == 8; }

// Reads one value per field of a SIZE, TYPE or COUNT line; false when there are too few.
bool ParsePerFieldLine(const std::string& key, std::istringstream& values, PcdHeader& h) {
  for (auto& f : h.fields) {
    if (key == "TYPE" && !(values >> f.type)) return false;
    if (key == "SIZE" && !(values >> f.size)) return false;
    if (key == "COUNT" && !(values >> f.count)) return false;
  }
  return true;
}

// Fills one header keyword's values into `h`; false on a malformed line.
bool ParseHeaderLine(const std::string& key, std::istringstream& values, PcdHeader& h) {
  if (key == "FIELDS") {
    std::string name;
    while (values >> name) h.fields.push_back({name});
    return !h.fields.empty();
  }
  if (key == "SIZE" || key == "TYPE" || key == "COUNT") return ParsePerFieldLine(key, values, h);
  if (key == "POINTS") return static_cast<bool>(values >> h.points);
  if (key == "DATA") return static_cast<bool>(values >> h.data);
  return true;  // VERSION, WIDTH, HEIGHT, VIEWPOINT: not needed to read the points
}

// Checks every field's SIZE and COUNT, lays the fields out in a record, and requires x, y, z
// to be single float32 values and rgb/rgba a single 4-byte value (it is read as 4 bytes).
Status LayOutFields(PcdHeader& h, const std::string& path) {
  for (auto& f : h.fields) {
    if (!ValidFieldSize(f.size)) {
      return InvalidArgument(fmt::format("{}: SIZE {} of field '{}' is not 1, 2, 4 or 8", path, f.size, f.name));
    }
    if (f.count < 1 || f.count > kMaxFieldCount) {
      return InvalidArgument(
          fmt::format("{}: COUNT {} of field '{}' is not in [1, {}]", path, f.count, f.name, kMaxFieldCount));
    }
    f.offset = h.point_size;
    h.point_size += f.size * f.count;  // at most 8 * 2^16 per field, 2^19 * fields in all
    if (h.point_size > (1 << 24)) return InvalidArgument(fmt::format("{}: a record of over 16 MiB", path));
  }
  for (const char* name : {"x", "y", "z", "rgb", "rgba"}) {
    const PcdField* f = FindField(h, name);
    if (!f) continue;
    const bool axis = name[0] != 'r';
    if (f->size != 4 || f->count != 1 || (axis && f->type != 'F')) {
      return InvalidArgument(fmt::format("{}: field '{}' must be one {} (SIZE 4, COUNT 1{})", path, name,
                                         axis ? "float32" : "packed 4-byte colour", axis ? ", TYPE F" : ""));
    }
  }
  return Status::Ok();
}

// Bounds POINTS by the bytes after the header: a binary record takes point_size bytes, an
// ascii value at least one character and one separator (the last separator may be missing).
Status CheckPointCount(const PcdHeader& h, size_t file_size, const std::string& path) {
  const size_t data_bytes = file_size - h.data_offset;
  size_t values = 0;
  for (const auto& f : h.fields) values += static_cast<size_t>(f.count);
  const bool binary = h.data == "binary";
  const size_t record_bytes = binary ? static_cast<size_t>(h.point_size) : 2 * values;
  const size_t limit = binary ? data_bytes / record_bytes : (data_bytes + 1) / record_bytes;
  if (static_cast<uint64_t>(h.points) > limit) {
    return InvalidArgument(fmt::format("{}: POINTS {} needs at least {} bytes of {} data per point, the file "
                                       "has {} bytes after its header (room for {}): truncated or corrupt",
                                       path, h.points, record_bytes, h.data, data_bytes, limit));
  }
  return Status::Ok();
}

StatusOr<PcdHeader> ParseHeader(const std::string& bytes, const std::string& path) {
  PcdHeader h;
  size_t pos = 0;
  while (pos < bytes.size() && h.data.empty()) {
    size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    const std::string line = bytes.substr(pos, end - pos);
    pos = std::min(end + 1, bytes.size());
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string key;
    in >> key;
    if (!ParseHeaderLine(key, in, h)) {
      return InvalidArgument(fmt::format("{}: malformed PCD header line '{}' (too few values?)", path, line));
    }
  }
  if (h.data.empty() || h.points < 0 || !FindField(h, "x") || !FindField(h, "y") ||
      !FindField(h, "z")) {
    return InvalidArgument(fmt::format("{}: PCD header lacks DATA, POINTS or x/y/z fields", path));
  }
  if (h.data != "binary" && h.data != "ascii") {
    return InvalidArgument(
        fmt::format("{}: PCD DATA '{}' is not supported (use binary or ascii)", path, h.data));
  }
  CMAP_RETURN_IF_ERROR(LayOutFields(h, path));
  h.data_offset = pos;
  CMAP_RETURN_IF_ERROR(CheckPointCount(h, bytes.size(), path));
  return h;
}

void ResizeCloud(ScanCloud& cloud, int64_t n, bool rgb) {
  cloud.xyz.resize(3, n);
  cloud.rgb.resize(3, rgb ? n : 0);
}

Status ReadBinaryRecords(const std::string& bytes, const PcdHeader& h, const std::string& path,
                         ScanCloud& cloud) {
  // ParseHeader bounded POINTS by the data bytes, so this product neither overflows nor
  // exceeds the file; checked again here because reading past it is the failure to avoid.
  const size_t need = h.data_offset + static_cast<size_t>(h.points) * h.point_size;
  if (bytes.size() < need) {
    return InvalidArgument(fmt::format("{}: truncated: POINTS {} need {} bytes, file has {}", path,
                                       h.points, need, bytes.size()));
  }
  const PcdField* axes[3] = {FindField(h, "x"), FindField(h, "y"), FindField(h, "z")};
  const PcdField* rgb = FindField(h, "rgb") ? FindField(h, "rgb") : FindField(h, "rgba");
  for (int64_t i = 0; i < h.points; ++i) {
    const char* rec = bytes.data() + h.data_offset + i * h.point_size;
    for (int a = 0; a < 3; ++a) std::memcpy(&cloud.xyz(a, i), rec + axes[a]->offset, 4);
    if (rgb) {
      uint32_t packed;
      std::memcpy(&packed, rec + rgb->offset, 4);
      cloud.rgb.col(i) << uint8_t(packed >> 16), uint8_t(packed >> 8), uint8_t(packed);
    }
  }
  return Status::Ok();
}

Status ReadAsciiRecords(const std::string& bytes, const PcdHeader& h, const std::string& path,
                        ScanCloud& cloud) {
  std::istringstream in(bytes.substr(h.data_offset));
  const int ix = FindField(h, "x") - h.fields.data(), iy = FindField(h, "y") - h.fields.data();
  const int iz = FindField(h, "z") - h.fields.data();
  const PcdField* rgb_field = FindField(h, "rgb") ? FindField(h, "rgb") : FindField(h, "rgba");
  const int irgb = rgb_field ? static_cast<int>(rgb_field - h.fields.data()) : -1;
  for (int64_t i = 0; i < h.points; ++i) {
    for (int f = 0; f < static_cast<int>(h.fields.size()); ++f) {
      for (int c = 0; c < h.fields[f].count; ++c) {
        double v;
        if (!(in >> v)) {
          return InvalidArgument(fmt::format("{}: point {} of {} is malformed", path, i, h.points));
        }
        if (f == ix || f == iy || f == iz) cloud.xyz(f == ix ? 0 : f == iy ? 1 : 2, i) = float(v);
        if (f == irgb) {
          // PCL writes float-typed rgb as the float whose bits are the packed colour.
          uint32_t packed = 0;
          if (rgb_field->type == 'F') {
            const float fv = static_cast<float>(v);
            std::memcpy(&packed, &fv, 4);
          } else if (v >= 0.0 && v < 4294967296.0) {  // converting outside uint32's range is UB
            packed = static_cast<uint32_t>(v);
          } else {
            return InvalidArgument(fmt::format("{}: point {}: rgb {} is not a 32-bit colour", path, i, v));
          }
          cloud.rgb.col(i) << uint8_t(packed >> 16), uint8_t(packed >> 8), uint8_t(packed);
        }
      }
    }
  }
  return Status::Ok();
}

// Temporary file + rename like WriteFileAtomically, but without fsync: a scan is cheap to
// regenerate, and one fsync per scan (~9,000 per lunar_team run) would dominate `cmap sim`.
Status WriteUnsynced(const std::string& path, const std::string& contents) {
  const std::string tmp = path + ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) return IoError(fmt::format("cannot create '{}'", tmp));
  const bool written = std::fwrite(contents.data(), 1, contents.size(), f) == contents.size();
  if (std::fclose(f) != 0 || !written) {
    std::remove(tmp.c_str());
    return IoError(fmt::format("cannot write '{}'", tmp));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return IoError(fmt::format("cannot rename '{}' to '{}'", tmp, path));
  }
  return Status::Ok();
}

}  // namespace

Status WriteScan(const std::string& path, const ScanCloud& cloud) {
  const int64_t n = cloud.xyz.cols();
  const bool rgb = cloud.has_rgb();
  if (rgb && cloud.rgb.cols() != n) {
    return InvalidArgument(fmt::format("{}: {} colours for {} points", path, cloud.rgb.cols(), n));
  }
  std::string out = fmt::format(
      "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z{}\nSIZE 4 4 4{}\n"
      "TYPE F F F{}\nCOUNT 1 1 1{}\nWIDTH {}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {}\n"
      "DATA binary\n",
      rgb ? " rgb" : "", rgb ? " 4" : "", rgb ? " U" : "", rgb ? " 1" : "", n, n);
  const size_t header = out.size();
  const int point_size = rgb ? 16 : 12;
  out.resize(header + n * point_size);
  char* dst = out.data() + header;
  for (int64_t i = 0; i < n; ++i, dst += point_size) {
    std::memcpy(dst, cloud.xyz.col(i).data(), 12);
    if (rgb) {
      const uint32_t packed = PackRgb(cloud.rgb(0, i), cloud.rgb(1, i), cloud.rgb(2, i));
      std::memcpy(dst + 12, &packed, 4);
    }
  }
  return WriteUnsynced(path, out);
}

StatusOr<ScanCloud> ReadScan(const std::string& path) {
  if (!std::filesystem::exists(path))
    return NotFound(fmt::format("scan '{}' does not exist", path));
  auto bytes = ReadFileToString(path);
  if (!bytes.ok()) return bytes.status();
  auto header = ParseHeader(*bytes, path);
  if (!header.ok()) return header.status();
  ScanCloud cloud;
  ResizeCloud(cloud, header->points, FindField(*header, "rgb") || FindField(*header, "rgba"));
  if (header->data == "binary") {
    CMAP_RETURN_IF_ERROR(ReadBinaryRecords(*bytes, *header, path, cloud));
  } else {  // ParseHeader admits only binary and ascii
    CMAP_RETURN_IF_ERROR(ReadAsciiRecords(*bytes, *header, path, cloud));
  }
  return cloud;
}

std::string ScanPath(const std::string& robot_dir, int index) {
  return fmt::format("{}/scans/{:06d}.pcd", robot_dir, index);
}

}  // namespace cmap

#include "report/cloud_sample.h"

#include <fmt/format.h>

#include <cassert>
#include <cstring>
#include <map>
#include <sstream>
#include <vector>

#include "io/trajectory_io.h"

namespace cmap::report {
namespace {

// Byte size of each PLY scalar type.
const std::map<std::string, int>& ScalarSizes() {
  static const std::map<std::string, int> sizes = {
      {"char", 1},  {"uchar", 1},  {"int8", 1},    {"uint8", 1},   {"short", 2},  {"ushort", 2},
      {"int16", 2}, {"uint16", 2}, {"int", 4},     {"uint", 4},    {"int32", 4},  {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  return sizes;
}

struct VertexLayout {
  std::size_t count = 0;
  std::size_t stride = 0;
  std::map<std::string, std::pair<std::size_t, std::string>> properties;  // name -> offset, type
  std::size_t data_offset = 0;  // first byte after end_header
};

StatusOr<VertexLayout> ParseHeader(const std::string& text, const std::string& path) {
  const auto bad = [&](const std::string& why) { return InvalidArgument(fmt::format("{}: {}", path, why)); };
  const std::size_t end = text.find("end_header\n");
  if (text.rfind("ply\n", 0) != 0 || end == std::string::npos) return bad("not a PLY file");
  VertexLayout layout;
  layout.data_offset = end + std::strlen("end_header\n");
  std::istringstream header(text.substr(0, end));
  bool in_vertex = false, seen_element = false;
  for (std::string line; std::getline(header, line);) {
    std::istringstream words(line);
    std::string word, type, name;
    words >> word;
    if (word == "format" && (words >> type, type != "binary_little_endian")) return bad("not binary_little_endian");
    if (word == "element") {
      words >> name >> layout.count;
      if (seen_element && name == "vertex") return bad("vertex is not the first element");
      in_vertex = !seen_element && name == "vertex";
      seen_element = true;
    }
    if (word != "property" || !in_vertex) continue;
    words >> type >> name;
    const auto size = ScalarSizes().find(type);
    if (size == ScalarSizes().end()) return bad("vertex property '" + line + "' is not a scalar");
    layout.properties[name] = {layout.stride, type};
    layout.stride += static_cast<std::size_t>(size->second);
  }
  for (const auto& [name, type] : {std::pair{"x", "float"}, std::pair{"y", "float"}, std::pair{"z", "float"},
                                   std::pair{"red", "uchar"}, std::pair{"green", "uchar"}, std::pair{"blue", "uchar"}}) {
    const auto it = layout.properties.find(name);
    if (it == layout.properties.end() || it->second.second != type) {
      return bad(fmt::format("vertex property {} {} is missing", type, name));
    }
  }
  if (text.size() < layout.data_offset + layout.count * layout.stride) return bad("shorter than its header says");
  return layout;
}

}  // namespace

StatusOr<CloudSample> ReadCloudSample(const std::string& ply_path, std::size_t max_points) {
  assert(max_points >= 1);
  StatusOr<std::string> text = ReadFileToString(ply_path);
  if (!text.ok()) return text.status();
  auto layout = ParseHeader(*text, ply_path);
  if (!layout.ok()) return layout.status();
  const std::size_t step = std::max<std::size_t>(1, (layout->count + max_points - 1) / max_points);
  const std::size_t kept = (layout->count + step - 1) / step;
  CloudSample sample;
  sample.total_points = layout->count;
  sample.xyz_in_world.resize(3, static_cast<Eigen::Index>(kept));
  sample.rgb.resize(3, static_cast<Eigen::Index>(kept));
  const char* data = text->data() + layout->data_offset;
  const auto& p = layout->properties;
  const std::size_t xyz[3] = {p.at("x").first, p.at("y").first, p.at("z").first};
  const std::size_t rgb[3] = {p.at("red").first, p.at("green").first, p.at("blue").first};
  for (std::size_t i = 0, k = 0; i < layout->count; i += step, ++k) {
    const char* vertex = data + i * layout->stride;
    for (int a = 0; a < 3; ++a) {
      float v = 0.0f;
      std::memcpy(&v, vertex + xyz[a], sizeof v);  // little-endian host (x86-64, arm64)
      sample.xyz_in_world(a, static_cast<Eigen::Index>(k)) = v;
      sample.rgb(a, static_cast<Eigen::Index>(k)) = static_cast<std::uint8_t>(vertex[rgb[a]]);
    }
  }
  return sample;
}

}  // namespace cmap::report

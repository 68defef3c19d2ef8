#include "io/key_stamps.h"

#include <fmt/format.h>

#include <cmath>
#include <sstream>

#include "io/trajectory_io.h"

namespace cmap {
namespace {

constexpr const char* kHeader = "key,stamp_s";

}  // namespace

Status WriteKeyStamps(const std::string& path, const std::map<Key, double>& stamps) {
  std::string out = std::string(kHeader) + "\n";
  for (const auto& [key, stamp] : stamps) out += fmt::format("{},{:.9f}\n", key, stamp);
  return WriteFileAtomically(path, out);
}

StatusOr<std::map<Key, double>> ReadKeyStamps(const std::string& path) {
  auto text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  std::istringstream in(*text);
  std::string line;
  if (!std::getline(in, line) || line != kHeader) {
    return InvalidArgument(fmt::format("{}:1: expected the header '{}'", path, kHeader));
  }
  std::map<Key, double> stamps;
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    std::istringstream cells(line);
    Key key = 0;
    double stamp = 0.0;
    char comma = 0;
    std::string rest;
    if (!(cells >> key >> comma >> stamp) || comma != ',' || (cells >> rest) || !std::isfinite(stamp)) {
      return InvalidArgument(fmt::format("{}:{}: '{}' is not 'key,stamp_s'", path, number, line));
    }
    if (!stamps.emplace(key, stamp).second) {
      return InvalidArgument(fmt::format("{}:{}: key {} repeats", path, number, KeyToString(key)));
    }
  }
  return stamps;
}

}  // namespace cmap

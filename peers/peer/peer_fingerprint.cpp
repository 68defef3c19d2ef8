#include "peers/peer/peer_fingerprint.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "io/trajectory_io.h"

namespace cmap::peers {
namespace {

namespace fs = std::filesystem;

// FNV-1a over each file's name and contents in turn: a change to either, or
// a file added or gone, changes the result.
StatusOr<std::uint64_t> HashFiles(const std::vector<fs::path>& files) {
  std::uint64_t h = 14695981039346656037ULL;
  auto mix = [&h](const std::string& bytes) {
    for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ULL;
  };
  for (const fs::path& file : files) {
    auto text = ReadFileToString(file.string());
    if (!text.ok()) return text.status();
    mix(file.filename().string());
    mix(*text);
  }
  return h;
}

}  // namespace

StatusOr<std::string> DataFingerprint(const PeerConfig& config) {
  std::vector<fs::path> files;
  if (config.dataset.empty() && config.g2o_folder.empty()) {
    return InvalidArgument("no data: set data.g2o_folder or data.dataset, or pass --data");
  }
  if (config.dataset.empty()) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(config.g2o_folder, ec)) {
      if (entry.path().extension() == ".g2o") files.push_back(entry.path());
    }
    if (ec) return IoError(fmt::format("cannot list {}: {}", config.g2o_folder, ec.message()));
    std::sort(files.begin(), files.end());
    auto h = HashFiles(files);
    if (!h.ok()) return h.status();
    return fmt::format("g2o {:016x}", *h);
  }
  if (config.live.enabled) {  // the data arrives on topics: only the team and the options are known
    files = {fs::path(config.dataset) / "dataset.yaml"};
    if (!config.front_end_config.empty()) files.push_back(config.front_end_config);
    auto h = HashFiles(files);
    if (!h.ok()) return h.status();
    return fmt::format("live {} {:016x}", config.robot_name, *h);
  }
  files = {fs::path(config.dataset) / "dataset.yaml", fs::path(config.dataset) / config.robot_name / "odometry.tum"};
  if (!config.front_end_config.empty()) files.push_back(config.front_end_config);
  auto h = HashFiles(files);
  if (!h.ok()) return h.status();
  return fmt::format("recording {} {:016x}", config.robot_name, *h);
}

}  // namespace cmap::peers

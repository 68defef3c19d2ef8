// Where tests find the source tree, the read-only shared data and the cmap
// binary, and where they write.
#pragma once

#include <stdlib.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace cmap::testing {

inline std::filesystem::path SourceDir() {
  const char* dir = std::getenv("CMAP_SOURCE_DIR");
  return dir ? std::filesystem::path(dir) : std::filesystem::current_path();
}

// ../shared/data beside the checkout (CI lays shared/ next to the clone).
inline std::filesystem::path SharedData(const std::string& relative = "") {
  if (const char* dir = std::getenv("CMAP_SHARED_DATA")) return std::filesystem::path(dir) / relative;
  return SourceDir().parent_path() / "shared" / "data" / relative;
}

// The cmap tool of this build (ctest sets CMAP_BINARY_DIR; by hand, from the
// source folder, build/).
inline std::filesystem::path CmapBinary() {
  const char* build = std::getenv("CMAP_BINARY_DIR");
  return std::filesystem::path(build ? build : "build") / "bin" / "cmap";
}

// A folder of a test's own: made fresh with mkdtemp under the system's temp
// folder, so it never names a folder that was there before, and removed with
// everything in it when this object goes. Throws when it cannot be made.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix) {
    std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "_XXXXXX")).string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + pattern);
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace cmap::testing

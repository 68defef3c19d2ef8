// Where tests find the source tree and the read-only shared data.
#pragma once

#include <cstdlib>
#include <filesystem>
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

}  // namespace cmap::testing

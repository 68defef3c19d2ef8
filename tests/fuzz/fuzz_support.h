// Helpers shared by the fuzz targets (tests/fuzz/README.md): a property check that aborts
// (so libFuzzer and the corpus driver both report it as a crash), the input as a string, and
// a scratch folder of the process's own for parsers that read files.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "tests/test_paths.h"

// A property every accepted or refused input must keep; a violation is a finding.
#define CMAP_FUZZ_CHECK(cond)                                                          \
  do {                                                                                 \
    if (!(cond)) {                                                                     \
      std::fprintf(stderr, "%s:%d: fuzz property failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                    \
    }                                                                                  \
  } while (0)

namespace cmap::fuzz {

inline std::string AsString(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// A folder made once per process (testing::ScratchDir: fresh from mkdtemp, removed at
// exit). Not thread-safe (libFuzzer and the corpus driver call a target from one thread).
struct Scratch {
  static const std::filesystem::path& Dir() {
    static const testing::ScratchDir dir("cmap_fuzz");
    return dir.path();
  }
};

// Writes `contents` to `path` (creating its folder); aborts when it cannot: that is the
// harness failing, not the parser.
inline void WriteFile(const std::filesystem::path& path, const std::string& contents) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << contents;
  if (!out.flush()) std::abort();
}

}  // namespace cmap::fuzz

#include "cmap/paths.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/trajectory_io.h"

namespace cmap::cli {
namespace fs = std::filesystem;
namespace {

fs::path RepositoryDir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return fs::current_path();
  return exe.parent_path().parent_path().parent_path();
}

}  // namespace

std::string SharedDataDir() {
  if (const char* env = std::getenv("CMAP_SHARED_DATA")) return env;
  for (const fs::path& p : {fs::current_path() / ".." / "shared" / "data",
                            RepositoryDir() / ".." / "shared" / "data"}) {
    if (fs::is_directory(p)) return fs::canonical(p).string();
  }
  return "";
}

std::string BenchmarksDocPath() { return (RepositoryDir() / "docs" / "BENCHMARKS.md").string(); }

bool UpdateBenchmarksSection(const std::string& name, const std::string& markdown,
                             std::string* error) {
  const std::string path = BenchmarksDocPath();
  std::string text = "# Benchmarks\n";
  if (fs::exists(path)) {
    auto read = ReadFileToString(path);
    if (!read.ok()) {
      *error = read.status().message();
      return false;
    }
    text = *read;
  }
  const std::string begin = "<!-- BEGIN " + name + " -->";
  const std::string end = "<!-- END " + name + " -->";
  const std::string block = begin + "\n" + markdown + (markdown.ends_with('\n') ? "" : "\n") + end;
  const auto b = text.find(begin);
  const auto e = b == std::string::npos ? std::string::npos : text.find(end, b);
  if (b == std::string::npos || e == std::string::npos) {
    text += (text.ends_with('\n') ? "\n" : "\n\n") + block + "\n";
  } else {
    text.replace(b, e + end.size() - b, block);
  }
  const Status s = WriteFileAtomically(path, text);
  if (!s.ok()) *error = s.message();
  return s.ok();
}

}  // namespace cmap::cli

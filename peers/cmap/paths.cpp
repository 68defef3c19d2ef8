#include "cmap/paths.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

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

std::string Describe(const fs::path& path, const std::error_code& ec) {
  return fmt::format("{}: {}", path.string(), ec.message());
}

// Every entry of `dir` (not `dir` itself). Entries are listed first: a
// directory changed while it is being iterated may skip some.
Status RemoveContents(const fs::path& dir) {
  std::error_code ec;
  std::vector<fs::path> entries;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    entries.push_back(it->path());
  if (ec) return IoError("cannot list " + Describe(dir, ec));
  for (const fs::path& entry : entries) {
    fs::remove_all(entry, ec);
    if (ec) return IoError("cannot remove " + Describe(entry, ec));
  }
  return Status::Ok();
}

Status WriteMarker(const fs::path& dir, const std::string& marker) {
  return WriteFileAtomically(
      (dir / marker).string(),
      "Written by cmap: the command that wrote this directory may clear it.\n");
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

std::string SelfBinary() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? "cmap" : self.string();
}

std::string DefaultPeerBinary() {
  // Beside cmap; "cmap" alone (not located) has no parent, which leaves "cmap-peer".
  return (fs::path(SelfBinary()).parent_path() / "cmap-peer").string();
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

StatusOr<OutputDir> PrepareOutputDir(const std::string& dir, const std::string& marker) {
  const fs::path path(dir);
  std::error_code ec;
  OutputDir out{dir, false};
  if (!fs::exists(path, ec)) {
    if (!fs::create_directories(path, ec) && ec)
      return IoError("cannot create " + Describe(path, ec));
    out.owned = true;
  } else if (!fs::is_directory(path, ec)) {
    return FailedPrecondition(dir + " exists and is not a directory");
  } else if (fs::exists(path / marker, ec)) {
    CMAP_RETURN_IF_ERROR(RemoveContents(path));  // an earlier output of this command
    out.owned = true;
  } else if (const bool empty = fs::is_empty(path, ec); ec) {
    return IoError("cannot list " + Describe(path, ec));
  } else if (!empty) {
    return FailedPrecondition(
        fmt::format("refusing to use {}: it is not empty and holds no {}, so it is not an earlier "
                    "output of this "
                    "command and nothing in it will be deleted; give a new or empty directory",
                    dir, marker));
  }
  CMAP_RETURN_IF_ERROR(WriteMarker(path, marker));
  return out;
}

Status RemoveOutputDir(const OutputDir& dir, const std::string& marker) {
  const fs::path path(dir.path);
  std::error_code ec;
  if (!fs::exists(path / marker, ec)) {
    return FailedPrecondition(fmt::format("not removing {}: its {} is gone", dir.path, marker));
  }
  CMAP_RETURN_IF_ERROR(RemoveContents(path));
  if (dir.owned && !fs::remove(path, ec) && ec)
    return IoError("cannot remove " + Describe(path, ec));
  return Status::Ok();
}

StatusOr<OutputDir> MakeTemporaryOutputDir(const std::string& prefix, const std::string& marker) {
  std::string name = (fs::temp_directory_path() / (prefix + "XXXXXX")).string();
  if (mkdtemp(name.data()) == nullptr)
    return IoError(fmt::format("cannot create {}: {}", name, std::strerror(errno)));
  CMAP_RETURN_IF_ERROR(WriteMarker(name, marker));
  return OutputDir{name, true};
}

}  // namespace cmap::cli

#include "io/trajectory_io.h"

#include <fcntl.h>

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

namespace cmap {

StatusOr<std::string> ReadFileToString(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound(fmt::format("cannot open '{}'", path));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return IoError(fmt::format("error reading '{}'", path));
  return ss.str();
}

Status WriteFileAtomically(const std::string& path, const std::string& contents) {
  const std::string tmp = fmt::format("{}.tmp.{}", path, ::getpid());
  {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) return IoError(fmt::format("cannot create '{}'", tmp));
    const bool written = std::fwrite(contents.data(), 1, contents.size(), f) == contents.size();
    const bool flushed = std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
    if (std::fclose(f) != 0 || !written || !flushed) {
      std::remove(tmp.c_str());
      return IoError(fmt::format("cannot write '{}'", tmp));
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    return IoError(fmt::format("cannot rename '{}' to '{}': {}", tmp, path, ec.message()));
  }
  // The rename is durable only once the directory entry is on disk too.
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  const int dir = ::open(parent.empty() ? "." : parent.c_str(), O_RDONLY | O_DIRECTORY);
  if (dir < 0) return IoError(fmt::format("cannot open the folder of '{}' to sync it", path));
  const bool synced = ::fsync(dir) == 0;
  ::close(dir);
  if (!synced) return IoError(fmt::format("cannot sync the folder of '{}'", path));
  return Status::Ok();
}

int RemoveStaleTemporaries(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  const std::string prefix = target.filename().string() + ".tmp.";
  int removed = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || name.size() == prefix.size()) continue;
    const std::string pid = name.substr(prefix.size());
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (std::stol(pid) == ::getpid()) continue;
    if (fs::remove(entry.path(), ec)) ++removed;
  }
  return removed;
}

StatusOr<Trajectory> ParseTum(const std::string& text, const std::string& source) {
  Trajectory out;
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream fields(line);
    double v[8];
    int n = 0;
    while (n < 8 && fields >> v[n]) ++n;
    std::string extra;
    if (n != 8 || (fields >> extra)) {
      return InvalidArgument(fmt::format("{}:{}: expected 8 numbers 'stamp tx ty tz qx qy qz qw'",
                                         source, line_number));
    }
    for (double x : v) {
      if (!std::isfinite(x)) {
        return InvalidArgument(fmt::format("{}:{}: non-finite value", source, line_number));
      }
    }
    StampedPose p;
    p.stamp_s = v[0];
    p.T_world_body.translation = {v[1], v[2], v[3]};
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      return InvalidArgument(
          fmt::format("{}:{}: quaternion norm {} is not 1", source, line_number, q.norm()));
    }
    p.T_world_body.rotation = q.normalized();
    out.push_back(p);
  }
  return out;
}

StatusOr<Trajectory> ReadTum(const std::string& path) {
  auto text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  return ParseTum(*text, path);
}

Status WriteTum(const std::string& path, const Trajectory& trajectory) {
  std::string out;
  for (const auto& p : trajectory) {
    const auto& t = p.T_world_body.translation;
    const auto& q = p.T_world_body.rotation;
    out += fmt::format("{:.9f} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g}\n", p.stamp_s,
                       t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
  }
  return WriteFileAtomically(path, out);
}

Status WriteKitti(const std::string& path, const Trajectory& trajectory) {
  std::string out;
  for (const auto& p : trajectory) {
    const Eigen::Matrix4d T = p.T_world_body.Matrix();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) out += fmt::format("{:.9g}{}", T(r, c), (r == 2 && c == 3) ? "\n" : " ");
  }
  return WriteFileAtomically(path, out);
}

}  // namespace cmap

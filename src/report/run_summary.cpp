#include "report/run_summary.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/trajectory_io.h"

namespace cmap::report {
namespace {

using nlohmann::json;
constexpr const char* kFormat = "cmap-run-summary";

json RobotJson(const RobotRunSummary& r) {
  return {{"name", r.name},
          {"robot", r.robot},
          {"estimate_tum", r.estimate_tum},
          {"keyframe_period_s", r.keyframe_period_s},
          {"in_team", r.in_team},
          {"separators", r.separators},
          {"loop_closures", r.loop_closures},
          {"bytes_sent", r.bytes_sent ? json(*r.bytes_sent) : json(nullptr)}};
}

// `j[key]` as T, or kInvalidArgument naming `where` and the key.
template <typename T>
Status Field(const json& j, const char* key, const std::string& where, T* out) {
  if (!j.is_object() || !j.contains(key)) {
    return InvalidArgument(fmt::format("{}: '{}' is missing", where, key));
  }
  try {
    *out = j.at(key).get<T>();
  } catch (const json::exception&) {
    return InvalidArgument(fmt::format("{}: '{}' has the wrong type", where, key));
  }
  return Status::Ok();
}

// A path inside the run folder: relative and never climbing out of it.
bool StaysInside(const std::string& relative) {
  const std::filesystem::path p(relative);
  if (p.empty() || p.is_absolute()) return false;
  for (const auto& part : p) {
    if (part == "..") return false;
  }
  return true;
}

StatusOr<RobotRunSummary> ParseRobot(const json& j, const std::string& where) {
  RobotRunSummary r;
  CMAP_RETURN_IF_ERROR(Field(j, "name", where, &r.name));
  CMAP_RETURN_IF_ERROR(Field(j, "robot", where, &r.robot));
  CMAP_RETURN_IF_ERROR(Field(j, "estimate_tum", where, &r.estimate_tum));
  CMAP_RETURN_IF_ERROR(Field(j, "keyframe_period_s", where, &r.keyframe_period_s));
  CMAP_RETURN_IF_ERROR(Field(j, "in_team", where, &r.in_team));
  CMAP_RETURN_IF_ERROR(Field(j, "separators", where, &r.separators));
  CMAP_RETURN_IF_ERROR(Field(j, "loop_closures", where, &r.loop_closures));
  if (!(std::isfinite(r.keyframe_period_s) && r.keyframe_period_s > 0.0)) {
    return InvalidArgument(fmt::format("{}: keyframe_period_s must be positive", where));
  }
  if (!StaysInside(r.estimate_tum)) {
    return InvalidArgument(
        fmt::format("{}: estimate_tum '{}' must be relative to the run folder", where, r.estimate_tum));
  }
  if (j.contains("bytes_sent") && !j["bytes_sent"].is_null()) {
    std::uint64_t bytes = 0;
    CMAP_RETURN_IF_ERROR(Field(j, "bytes_sent", where, &bytes));
    r.bytes_sent = bytes;
  }
  return r;
}

}  // namespace

Status WriteRunSummary(const std::string& path, const RunSummary& summary) {
  json robots = json::array();
  for (const RobotRunSummary& r : summary.robots) robots.push_back(RobotJson(r));
  const json j = {{"format", kFormat},        {"version", kRunSummaryVersion},
                  {"command", summary.command}, {"dataset", summary.dataset},
                  {"robots", robots}};
  return WriteFileAtomically(path, j.dump(2) + "\n");
}

StatusOr<RunSummary> ReadRunSummary(const std::string& path) {
  if (!std::filesystem::exists(path)) {
    return NotFound(fmt::format(
        "{} does not exist: `cmap swarm --out DIR` and `cmap map --out DIR` write it", path));
  }
  StatusOr<std::string> text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  const json j = json::parse(*text, nullptr, false);
  if (j.is_discarded()) return InvalidArgument(fmt::format("{}: not JSON", path));
  std::string format;
  int version = 0;
  CMAP_RETURN_IF_ERROR(Field(j, "format", path, &format));
  CMAP_RETURN_IF_ERROR(Field(j, "version", path, &version));
  if (format != kFormat || version != kRunSummaryVersion) {
    return InvalidArgument(fmt::format("{}: format '{}' version {} is not {} version {}", path,
                                       format, version, kFormat, kRunSummaryVersion));
  }
  RunSummary summary;
  CMAP_RETURN_IF_ERROR(Field(j, "command", path, &summary.command));
  CMAP_RETURN_IF_ERROR(Field(j, "dataset", path, &summary.dataset));
  if (!j.contains("robots") || !j["robots"].is_array()) {
    return InvalidArgument(fmt::format("{}: 'robots' must be an array", path));
  }
  for (std::size_t i = 0; i < j["robots"].size(); ++i) {
    auto robot = ParseRobot(j["robots"][i], fmt::format("{}: robots[{}]", path, i));
    if (!robot.ok()) return robot.status();
    summary.robots.push_back(std::move(*robot));
  }
  return summary;
}

}  // namespace cmap::report

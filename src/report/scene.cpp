#include "report/scene.h"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "report/figures.h"

namespace cmap::report {
namespace {

using nlohmann::json;

// The centre of the cloud's finite points, else of the ground-truth paths.
Eigen::Vector3d Origin(const std::vector<RobotResult>& robots, const std::optional<CloudSample>& cloud) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double n = 0;
  if (cloud) {
    for (Eigen::Index i = 0; i < cloud->xyz_in_world.cols(); ++i) {
      if (!cloud->xyz_in_world.col(i).allFinite()) continue;
      sum += cloud->xyz_in_world.col(i).cast<double>();
      ++n;
    }
  }
  for (const RobotResult& r : robots) {
    if (n > 0) break;
    const Trajectory& path = r.scored ? r.groundtruth : r.estimate_in_world;
    for (const StampedPose& p : path) sum += p.T_world_body.translation;
    n += static_cast<double>(path.size());
  }
  return n > 0 ? Eigen::Vector3d(sum / n) : Eigen::Vector3d::Zero();
}

json Points(const std::optional<CloudSample>& cloud, const Eigen::Vector3d& origin) {
  std::vector<float> xyz;
  std::vector<std::uint8_t> rgb;
  if (cloud) {
    for (Eigen::Index i = 0; i < cloud->xyz_in_world.cols(); ++i) {
      if (!cloud->xyz_in_world.col(i).allFinite()) continue;
      for (int a = 0; a < 3; ++a) {
        xyz.push_back(static_cast<float>(cloud->xyz_in_world(a, i) - origin[a]));
        rgb.push_back(cloud->rgb(a, i));
      }
    }
  }
  return {{"count", rgb.size() / 3},
          {"xyz", Base64(xyz.data(), xyz.size() * sizeof(float))},
          {"rgb", Base64(rgb.data(), rgb.size())}};
}

json Path(const Trajectory& trajectory, const Eigen::Vector3d& origin, std::size_t max_points) {
  std::vector<std::size_t> kept;
  const std::size_t step = std::max<std::size_t>(1, (trajectory.size() + max_points - 1) / std::max<std::size_t>(1, max_points));
  for (std::size_t i = 0; i < trajectory.size(); i += step) kept.push_back(i);
  if (!kept.empty() && kept.back() + 1 != trajectory.size()) kept.push_back(trajectory.size() - 1);
  json xyz = json::array();
  for (std::size_t i : kept) {
    const Eigen::Vector3d p = trajectory[i].T_world_body.translation - origin;
    for (int a = 0; a < 3; ++a) xyz.push_back(std::round(p[a] * 1000.0) / 1000.0);  // millimetres
  }
  return xyz;
}

// A JSON text safe inside <script>: "</" (as in "</script>") becomes "<\/".
std::string ScriptSafe(std::string text) {
  for (std::size_t pos = text.find("</"); pos != std::string::npos; pos = text.find("</", pos + 3)) {
    text.replace(pos, 2, "<\\/");
  }
  return text;
}

}  // namespace

std::string Base64(const void* data, std::size_t size) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (std::size_t i = 0; i < size; i += 3) {
    const std::uint32_t b0 = bytes[i], b1 = i + 1 < size ? bytes[i + 1] : 0, b2 = i + 2 < size ? bytes[i + 2] : 0;
    const std::uint32_t triple = (b0 << 16) | (b1 << 8) | b2;
    out += kAlphabet[(triple >> 18) & 63];
    out += kAlphabet[(triple >> 12) & 63];
    out += i + 1 < size ? kAlphabet[(triple >> 6) & 63] : '=';
    out += i + 2 < size ? kAlphabet[triple & 63] : '=';
  }
  return out;
}

std::string SceneScript(const std::vector<RobotResult>& robots,
                        const std::optional<CloudSample>& cloud, std::size_t max_path_points) {
  const Eigen::Vector3d origin = Origin(robots, cloud);
  json paths = json::array();
  for (const RobotResult& r : robots) {
    const std::string colour = RobotHexColour(r.run.robot);
    paths.push_back({{"name", r.run.name + " ground truth"}, {"kind", "groundtruth"}, {"colour", "#000000"},
                     {"xyz", Path(r.groundtruth, origin, max_path_points)}});
    paths.push_back({{"name", r.run.name + " odometry"}, {"kind", "odometry"}, {"colour", colour},
                     {"xyz", Path(r.odometry_in_world, origin, max_path_points)}});
    paths.push_back({{"name", r.run.name + " optimised"}, {"kind", "optimised"}, {"colour", colour},
                     {"xyz", Path(r.estimate_in_world, origin, max_path_points)}});
  }
  const json scene = {{"origin", {origin.x(), origin.y(), origin.z()}},
                      {"points", Points(cloud, origin)},
                      {"paths", paths}};
  return "window.CMAP_SCENE = " + ScriptSafe(scene.dump()) + ";\n";
}

}  // namespace cmap::report

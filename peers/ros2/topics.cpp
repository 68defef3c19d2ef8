#include "peers/ros2/topics.h"

#include <cctype>

namespace cmap::peers::ros2 {

Status CheckRobotNamespace(const std::string& robot) {
  const auto valid = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  bool ok = !robot.empty() && std::isalpha(static_cast<unsigned char>(robot[0]));
  for (char c : robot) ok = ok && valid(c);
  if (ok) return Status::Ok();
  return InvalidArgument("robot name '" + robot +
                         "' is not a ROS namespace (a letter, then letters, digits or '_')");
}

std::string PointsTopic(const std::string& robot) { return "rt/" + robot + "/points"; }
std::string OdomTopic(const std::string& robot) { return "rt/" + robot + "/odom"; }
std::string DetectionsTopic(const std::string& robot) { return "rt/" + robot + "/detections"; }
std::string PathTopic(const std::string& robot) { return "rt/" + robot + "/path"; }
std::string MapCloudTopic(const std::string& robot) { return "rt/" + robot + "/map_cloud"; }
std::string TeamPathTopic(const std::string& robot, const std::string& other) {
  return "rt/" + robot + "/team/" + other + "/path";
}
std::string ElevationCloudTopic(const std::string& robot) { return "rt/" + robot + "/elevation_cloud"; }

}  // namespace cmap::peers::ros2

// ImportRosbag in a build without Debian's ROS 1 packages (cmake/CmapRos1.cmake found them
// missing): the command is still there and says how to get it.
#include "io/rosbag_import.h"
#include "io/rosbag_write.h"

namespace cmap {

StatusOr<RosbagImportSummary> ImportRosbag(const std::string&, const std::string&,
                                           const RosbagImportOptions&, const RosbagProgressCallback&) {
  return FailedPrecondition(
      "this cmap was built without ROS 1 bag support: run scripts/deps.sh (librosbag-storage-dev and "
      "the message packages), then cmake again");
}

Status WriteRobotRosbag(const RobotDataset&, const std::string&, double) {
  return FailedPrecondition("this cmap was built without ROS 1 bag support: run scripts/deps.sh, then cmake again");
}

}  // namespace cmap

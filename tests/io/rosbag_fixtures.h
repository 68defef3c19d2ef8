// Fixtures, not tests: bags for rosbag_import_test and imported_map_test, written with
// Debian's rosbag writer. A library of its own, compiled as C++17 for the ROS message
// headers, so that the tests (which include C++20 project headers) see no ROS type. Every
// function throws std::runtime_error (or rosbag's exception) when it cannot write, which
// fails the calling test.
#pragma once

#include <string>
#include <vector>

#include "io/dataset.h"
#include "io/rosbag_import.h"

namespace cmap::testing {

// Stamps in the bags are the dataset's plus this: the simulator's clock starts at 0, a
// robot's at UNIX time.
inline constexpr double kBagEpochS = 1.7e9;

// `robot`'s recording as a ROS 1 robot records it, every stamp kBagEpochS later:
//   /points      PointCloud2, x y z float32 and a fourth float32: packed rgb for a coloured
//                scan, else an intensity
//   /odom        nav_msgs/Odometry, frame_id odom_frame, child_frame_id body_frame
//   /groundtruth geometry_msgs/PoseStamped in "world"
//   /detections  PoseWithCovarianceStamped, frame_id "<target>/base_link"
//   /tf_static   body_frame -> sensor frame (T_body_sensor)
void WriteRobotBag(const RobotDataset& robot, const std::string& path);

// What imports such a bag back as `robot`: its name and id, and the topics above.
RosbagImportOptions ImportOptionsFor(const RobotDataset& robot);

enum class SmallCloud {
  kFloat64WithNaN,  // 2 x 2 organised, float64 x y z around an intensity, padded rows, 1 NaN
  kWithoutZ,        // fields x, y, intensity (float32)
};

// Robot "rover": three clouds on /cloud at 0, 0.1, 0.2 s (frame rover/lidar; the float64
// cloud's finite points are (1 2 3), (4 5 6), (7 8 9)), geometry_msgs/PoseStamped on /pose
// at `pose_stamps_s` in rover/odom (received in the order given), and, `with_tf_static`,
// rover/base_link -> rover/lidar = 1 m up on /tf_static.
void WriteSmallBag(const std::string& path, const std::vector<double>& pose_stamps_s,
                   bool with_tf_static, SmallCloud cloud = SmallCloud::kFloat64WithNaN);

}  // namespace cmap::testing

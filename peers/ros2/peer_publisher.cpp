#include "peers/ros2/peer_publisher.h"

#include <map>
#include <string>

#include "nav_msgsPubSubTypes.h"
#include "peers/ros2/conversions.h"
#include "peers/ros2/ros2_participant.h"
#include "sensor_msgsPubSubTypes.h"
#include "tf2_msgsPubSubTypes.h"

namespace cmap::peers::ros2 {

namespace dds = eprosima::fastdds::dds;

FrameTransform MapToOdom(double stamp_s, const std::string& odom_frame, const Pose3& T_map_body,
                         const Pose3& T_odom_body) {
  return {stamp_s, kMapFrame, odom_frame, (T_map_body * T_odom_body.Inverse()).Normalized()};
}

struct PeerPublisher::Impl {
  std::unique_ptr<Ros2Participant> participant;
  dds::DataWriter* path = nullptr;
  dds::DataWriter* tf = nullptr;
  dds::DataWriter* map_cloud = nullptr;
  dds::DataWriter* elevation_cloud = nullptr;
  std::string robot;
  std::map<std::string, dds::DataWriter*> team_paths;  // by the other robot's name
};

PeerPublisher::PeerPublisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PeerPublisher::~PeerPublisher() = default;

StatusOr<std::unique_ptr<PeerPublisher>> PeerPublisher::Create(const std::string& robot,
                                                               const Ros2DdsOptions& options) {
  CMAP_RETURN_IF_ERROR(CheckRobotNamespace(robot));
  auto impl = std::make_unique<Impl>();
  auto participant = Ros2Participant::Create("cmap-peer-ros2/" + robot, options);
  if (!participant.ok()) return participant.status();
  impl->participant = std::move(*participant);
  impl->robot = robot;
  auto path =
      impl->participant->CreateWriter<nav_msgs::msg::PathPubSubType>(PathTopic(robot), kSensorQos);
  if (!path.ok()) return path.status();
  auto tf = impl->participant->CreateWriter<tf2_msgs::msg::TFMessagePubSubType>(kTfTopic, kTfQos);
  if (!tf.ok()) return tf.status();
  using Cloud = sensor_msgs::msg::PointCloud2PubSubType;
  auto map_cloud = impl->participant->CreateWriter<Cloud>(MapCloudTopic(robot), kMapQos);
  if (!map_cloud.ok()) return map_cloud.status();
  auto elevation_cloud = impl->participant->CreateWriter<Cloud>(ElevationCloudTopic(robot), kMapQos);
  if (!elevation_cloud.ok()) return elevation_cloud.status();
  impl->path = *path;
  impl->tf = *tf;
  impl->map_cloud = *map_cloud;
  impl->elevation_cloud = *elevation_cloud;
  return std::unique_ptr<PeerPublisher>(new PeerPublisher(std::move(impl)));
}

Status PeerPublisher::Publish(const PeerRos2Outputs& outputs) {
  nav_msgs::msg::Path path = ToRos2(outputs.path);
  if (!impl_->path->write(&path)) return Internal("the path writer refused a path");
  if (!outputs.T_map_odom) return Status::Ok();
  tf2_msgs::msg::TFMessage tf = ToRos2(std::vector<FrameTransform>{*outputs.T_map_odom});
  if (!impl_->tf->write(&tf)) return Internal("the tf writer refused a transform");
  return Status::Ok();
}

Status PeerPublisher::PublishMap(const StampedCloud& team_cloud, const StampedCloud& elevation_cloud) {
  sensor_msgs::msg::PointCloud2 cloud = ToRos2(team_cloud);
  if (!impl_->map_cloud->write(&cloud)) return Internal("the map cloud writer refused a cloud");
  sensor_msgs::msg::PointCloud2 elevation = ToRos2(elevation_cloud);
  if (!impl_->elevation_cloud->write(&elevation)) return Internal("the elevation cloud writer refused a cloud");
  return Status::Ok();
}

Status PeerPublisher::PublishTeamPath(const std::string& other, const StampedPath& path) {
  auto it = impl_->team_paths.find(other);
  if (it == impl_->team_paths.end()) {
    CMAP_RETURN_IF_ERROR(CheckRobotNamespace(other));
    auto writer = impl_->participant->CreateWriter<nav_msgs::msg::PathPubSubType>(
        TeamPathTopic(impl_->robot, other), kSensorQos);
    if (!writer.ok()) return writer.status();
    it = impl_->team_paths.emplace(other, *writer).first;
  }
  nav_msgs::msg::Path message = ToRos2(path);
  if (!it->second->write(&message)) return Internal("the team path writer refused a path");
  return Status::Ok();
}

}  // namespace cmap::peers::ros2

#include "peers/ros2/robot_publisher.h"

#include "geometry_msgsPubSubTypes.h"
#include "nav_msgsPubSubTypes.h"
#include "peers/ros2/conversions.h"
#include "peers/ros2/ros2_participant.h"
#include "sensor_msgsPubSubTypes.h"
#include "tf2_msgsPubSubTypes.h"

namespace cmap::peers::ros2 {

namespace dds = eprosima::fastdds::dds;

struct RobotPublisher::Impl {
  std::unique_ptr<Ros2Participant> participant;
  dds::DataWriter* points = nullptr;
  dds::DataWriter* odom = nullptr;
  dds::DataWriter* detections = nullptr;
  dds::DataWriter* tf_static = nullptr;

  Status Open(const std::string& robot, const Ros2DdsOptions& options) {
    auto created = Ros2Participant::Create("cmap-replay/" + robot, options);
    if (!created.ok()) return created.status();
    participant = std::move(*created);
    auto p = participant->CreateWriter<sensor_msgs::msg::PointCloud2PubSubType>(PointsTopic(robot),
                                                                                kReplaySensorQos);
    auto o = participant->CreateWriter<nav_msgs::msg::OdometryPubSubType>(OdomTopic(robot),
                                                                          kReplaySensorQos);
    auto d = participant->CreateWriter<geometry_msgs::msg::PoseWithCovarianceStampedPubSubType>(
        DetectionsTopic(robot), kDetectionQos);
    auto t =
        participant->CreateWriter<tf2_msgs::msg::TFMessagePubSubType>(kTfStaticTopic, kTfStaticQos);
    for (const auto* w : {&p, &o, &d, &t}) {
      if (!w->ok()) return w->status();
    }
    points = *p;
    odom = *o;
    detections = *d;
    tf_static = *t;
    return Status::Ok();
  }
};

RobotPublisher::RobotPublisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RobotPublisher::~RobotPublisher() = default;

StatusOr<std::unique_ptr<RobotPublisher>> RobotPublisher::Create(const std::string& robot,
                                                                 const Ros2DdsOptions& options) {
  CMAP_RETURN_IF_ERROR(CheckRobotNamespace(robot));
  auto impl = std::make_unique<Impl>();
  CMAP_RETURN_IF_ERROR(impl->Open(robot, options));
  return std::unique_ptr<RobotPublisher>(new RobotPublisher(std::move(impl)));
}

Status RobotPublisher::PublishCloud(const StampedCloud& cloud) {
  sensor_msgs::msg::PointCloud2 msg = ToRos2(cloud);
  if (!impl_->points->write(&msg)) return Internal("the points writer refused a cloud");
  ++stats_.clouds;
  return Status::Ok();
}

Status RobotPublisher::PublishOdometry(const OdometrySample& odometry) {
  nav_msgs::msg::Odometry msg = ToRos2(odometry);
  if (!impl_->odom->write(&msg)) return Internal("the odometry writer refused a sample");
  ++stats_.odometry;
  return Status::Ok();
}

Status RobotPublisher::PublishDetection(const DetectionSample& detection) {
  geometry_msgs::msg::PoseWithCovarianceStamped msg = ToRos2(detection);
  if (!impl_->detections->write(&msg)) return Internal("the detections writer refused a sample");
  ++stats_.detections;
  return Status::Ok();
}

Status RobotPublisher::PublishStaticTransforms(const std::vector<FrameTransform>& transforms) {
  tf2_msgs::msg::TFMessage msg = ToRos2(transforms);
  if (!impl_->tf_static->write(&msg)) return Internal("the tf_static writer refused a message");
  stats_.transforms += static_cast<std::int64_t>(transforms.size());
  return Status::Ok();
}

bool RobotPublisher::WaitForSubscribers(int readers, double timeout_s) {
  return WaitForReaders({impl_->points, impl_->odom}, readers, timeout_s);
}

bool RobotPublisher::WaitForDetectionSubscribers(int readers, double timeout_s) {
  return WaitForReaders({impl_->detections}, readers, timeout_s);
}

bool RobotPublisher::Flush(double timeout_s) {
  return WaitForAcknowledgments({impl_->points, impl_->odom, impl_->detections, impl_->tf_static},
                                timeout_s);
}

}  // namespace cmap::peers::ros2

#include "peers/ros2/robot_publisher.h"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <cmath>
#include <thread>

#include "nav_msgsPubSubTypes.h"
#include "peers/ros2/conversions.h"
#include "peers/ros2/ros2_qos.h"
#include "sensor_msgsPubSubTypes.h"
#include "tf2_msgsPubSubTypes.h"

namespace cmap::peers::ros2 {
namespace {

namespace dds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

eprosima::fastrtps::Duration_t Seconds(double s) {
  const double whole = std::floor(s);
  return {static_cast<std::int32_t>(whole), static_cast<std::uint32_t>(std::lround((s - whole) * 1e9))};
}

}  // namespace

struct RobotPublisher::Impl {
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::DataWriter* points = nullptr;
  dds::DataWriter* odom = nullptr;
  dds::DataWriter* tf_static = nullptr;

  ~Impl() {
    if (!participant) return;
    participant->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }

  template <typename PubSubType>
  StatusOr<dds::DataWriter*> CreateWriter(const std::string& topic_name, const Ros2TopicQos& qos) {
    dds::TypeSupport type(new PubSubType());
    if (type.register_type(participant) != ReturnCode::RETCODE_OK) {
      return Internal("cannot register the type of " + topic_name);
    }
    dds::Topic* topic = participant->create_topic(topic_name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (!topic) return Internal("cannot create topic " + topic_name);
    dds::DataWriter* writer = publisher->create_datawriter(topic, MakeRos2WriterQos(qos));
    if (!writer) return Internal("cannot create the writer of " + topic_name);
    return writer;
  }

  Status Open(const std::string& robot, const RobotPublisherOptions& options) {
    participant = dds::DomainParticipantFactory::get_instance()->create_participant(
        options.domain_id, MakeRos2ParticipantQos("cmap-replay/" + robot, options.loopback_only));
    if (!participant) return Internal("cannot join DDS domain " + std::to_string(options.domain_id));
    publisher = participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    if (!publisher) return Internal("cannot create a DDS publisher");
    auto p = CreateWriter<sensor_msgs::msg::PointCloud2PubSubType>(PointsTopic(robot), kSensorQos);
    auto o = CreateWriter<nav_msgs::msg::OdometryPubSubType>(OdomTopic(robot), kSensorQos);
    auto t = CreateWriter<tf2_msgs::msg::TFMessagePubSubType>(kTfStaticTopic, kTfStaticQos);
    for (const auto* w : {&p, &o, &t}) {
      if (!w->ok()) return w->status();
    }
    points = *p;
    odom = *o;
    tf_static = *t;
    return Status::Ok();
  }
};

RobotPublisher::RobotPublisher(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RobotPublisher::~RobotPublisher() = default;

StatusOr<std::unique_ptr<RobotPublisher>> RobotPublisher::Create(const std::string& robot,
                                                                 const RobotPublisherOptions& options) {
  CMAP_RETURN_IF_ERROR(CheckRobotNamespace(robot));
  if (options.domain_id < 0 || options.domain_id > 232) {
    return InvalidArgument("DDS domain " + std::to_string(options.domain_id) + " is outside 0..232");
  }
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

Status RobotPublisher::PublishStaticTransforms(const std::vector<FrameTransform>& transforms) {
  tf2_msgs::msg::TFMessage msg = ToRos2(transforms);
  if (!impl_->tf_static->write(&msg)) return Internal("the tf_static writer refused a message");
  stats_.transforms += static_cast<std::int64_t>(transforms.size());
  return Status::Ok();
}

bool RobotPublisher::WaitForSubscribers(int readers, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  dds::PublicationMatchedStatus points, odom;
  while (true) {
    impl_->points->get_publication_matched_status(points);
    impl_->odom->get_publication_matched_status(odom);
    if (points.current_count >= readers && odom.current_count >= readers) return true;
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

bool RobotPublisher::Flush(double timeout_s) {
  bool all = true;
  for (dds::DataWriter* writer : {impl_->points, impl_->odom, impl_->tf_static}) {
    all = writer->wait_for_acknowledgments(Seconds(timeout_s)) == ReturnCode::RETCODE_OK && all;
  }
  return all;
}

}  // namespace cmap::peers::ros2

// Ros2Participant: a DDS participant with one publisher and one subscriber, whose writers
// and readers carry ROS 2 topics (ros2_qos.h). Internal to peers/ros2: the publishers of
// robot_publisher.h and peer_publisher.h and the subscriber of robot_subscriber.h own one
// each. Entities are deleted with the participant, which also stops every listener: a
// listener must outlive its participant.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <memory>
#include <string>

#include "common/status.h"
#include "peers/ros2/ros2_qos.h"
#include "peers/ros2/topics.h"

namespace cmap::peers::ros2 {

class Ros2Participant {
 public:
  // Joins options.domain_id (0..232, else INVALID_ARGUMENT) as participant `name`; INTERNAL
  // when Fast DDS refuses.
  static StatusOr<std::unique_ptr<Ros2Participant>> Create(const std::string& name,
                                                           const Ros2DdsOptions& options);
  ~Ros2Participant();
  Ros2Participant(const Ros2Participant&) = delete;
  Ros2Participant& operator=(const Ros2Participant&) = delete;

  // A writer of `topic_name` with the type of PubSubType (its DDS name, e.g.
  // nav_msgs::msg::dds_::Path_); INTERNAL naming the topic when Fast DDS refuses.
  template <typename PubSubType>
  StatusOr<eprosima::fastdds::dds::DataWriter*> CreateWriter(const std::string& topic_name,
                                                             const Ros2TopicQos& qos) {
    return CreateWriter(eprosima::fastdds::dds::TypeSupport(new PubSubType()), topic_name, qos);
  }
  // A reader of `topic_name` whose samples go to `listener` (not owned; called on Fast DDS's
  // threads until the participant is gone). INTERNAL naming the topic when Fast DDS refuses.
  template <typename PubSubType>
  StatusOr<eprosima::fastdds::dds::DataReader*> CreateReader(
      const std::string& topic_name, const Ros2TopicQos& qos,
      eprosima::fastdds::dds::DataReaderListener* listener) {
    return CreateReader(eprosima::fastdds::dds::TypeSupport(new PubSubType()), topic_name, qos,
                        listener);
  }

 private:
  Ros2Participant() = default;
  StatusOr<eprosima::fastdds::dds::DataWriter*> CreateWriter(
      eprosima::fastdds::dds::TypeSupport type, const std::string& topic_name,
      const Ros2TopicQos& qos);
  StatusOr<eprosima::fastdds::dds::DataReader*> CreateReader(
      eprosima::fastdds::dds::TypeSupport type, const std::string& topic_name,
      const Ros2TopicQos& qos, eprosima::fastdds::dds::DataReaderListener* listener);
  // The topic `topic_name` of `type`, created on first use (a writer and a reader of one
  // participant share it).
  StatusOr<eprosima::fastdds::dds::Topic*> FindOrCreateTopic(
      eprosima::fastdds::dds::TypeSupport type, const std::string& topic_name);
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
};

// Waits up to `timeout_s` for every writer of `writers` to have at least `readers` matched
// readers (true) or until the timeout (false).
bool WaitForReaders(std::initializer_list<eprosima::fastdds::dds::DataWriter*> writers, int readers,
                    double timeout_s);
// Waits up to `timeout_s` until each writer's samples are acknowledged; false on timeout.
// Waits up to `timeout_s` for every reader of `readers` to have at least one matched writer
// (true) or until the timeout (false).
bool WaitForWriters(std::initializer_list<eprosima::fastdds::dds::DataReader*> readers,
                    double timeout_s);
bool WaitForAcknowledgments(std::initializer_list<eprosima::fastdds::dds::DataWriter*> writers,
                            double timeout_s);

}  // namespace cmap::peers::ros2

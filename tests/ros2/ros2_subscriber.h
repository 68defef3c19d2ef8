// A ROS 2 subscriber's side of a DDS domain for tests, spelt out with Fast DDS and ROS 2's
// names alone (topic rt/..., type pkg::msg::dds_::Type_, reliable QoS): none of CMAP's
// reader code, so what it receives is what rviz2 or `ros2 topic echo` would. Loopback only.
#pragma once

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <gtest/gtest.h>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace cmap::ros2_test {

namespace dds = eprosima::fastdds::dds;

// Takes every sample of one topic as it arrives.
template <typename Msg>
class Collector : public dds::DataReaderListener {
 public:
  void on_data_available(dds::DataReader* reader) override {
    Msg msg;
    dds::SampleInfo info;
    while (reader->take_next_sample(&msg, &info) ==
           eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      std::lock_guard<std::mutex> lock(mutex_);
      samples_.push_back(msg);
    }
  }
  std::vector<Msg> samples() {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_;
  }

 private:
  std::mutex mutex_;  // guards samples_
  std::vector<Msg> samples_;
};

class Ros2Subscriber {
 public:
  explicit Ros2Subscriber(int domain) {
    dds::DomainParticipantQos qos;
    qos.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    qos.transport().user_transports.push_back(udp);
    participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(domain, qos);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  }
  ~Ros2Subscriber() {
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  // Subscribes to `topic_name`, whose type must be named `type_name`. Reliable; volatile or
  // transient local. Keep-last deep enough that the test, not the history, decides what is
  // counted (rviz2's depth 5 does not affect matching).
  template <typename PubSubType, typename Msg>
  void Read(const std::string& topic_name, const std::string& type_name, bool transient_local,
            Collector<Msg>* collector) {
    dds::TypeSupport type(new PubSubType());
    ASSERT_EQ(type.get_type_name(), type_name);
    if (participant_->find_type(type_name).empty()) type.register_type(participant_);
    dds::Topic* topic = participant_->create_topic(topic_name, type_name, dds::TOPIC_QOS_DEFAULT);
    ASSERT_NE(topic, nullptr) << topic_name;
    dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
    qos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    qos.durability().kind =
        transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
    qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    qos.history().depth = 100;
    qos.endpoint().history_memory_policy =
        eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    ASSERT_NE(subscriber_->create_datareader(topic, qos, collector), nullptr) << topic_name;
  }

 private:
  dds::DomainParticipant* participant_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
};

}  // namespace cmap::ros2_test

// A DDS participant that writes IDL samples as given, bypassing the
// conversions: how tests impersonate a broken or hostile peer. Uses the
// internal QoS of peers/dds so it matches real peers.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <chrono>
#include <map>
#include <thread>
#include <stdexcept>
#include <string>

#include "peers/dds/qos.h"

namespace cmap::peers::testing {

class RawParticipant {
 public:
  // Joins `options.domain_id` with the participant name of robot `robot`.
  RawParticipant(RobotId robot, const DdsOptions& options) : options_(options) {
    namespace dds = eprosima::fastdds::dds;
    participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(
        options.domain_id, MakeParticipantQos(robot, options));
    if (!participant_) throw std::runtime_error("cannot create participant");
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  }
  ~RawParticipant() {
    participant_->delete_contained_entities();
    eprosima::fastdds::dds::DomainParticipantFactory::get_instance()->delete_participant(
        participant_);
  }

  // The writer of topic `qos.name`, created on first use.
  template <typename PubSubType>
  eprosima::fastdds::dds::DataWriter* Writer(const TopicQos& qos) {
    namespace dds = eprosima::fastdds::dds;
    auto it = writers_.find(qos.name);
    if (it == writers_.end()) {
      dds::TypeSupport type(new PubSubType());
      type.register_type(participant_);
      dds::Topic* topic =
          participant_->create_topic(qos.name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
      it = writers_.emplace(qos.name, publisher_->create_datawriter(
                                          topic, MakeWriterQos(qos, options_))).first;
    }
    return it->second;
  }

  // Volatile samples reach only readers matched when they are written.
  template <typename PubSubType>
  bool WaitForReaders(const TopicQos& qos, int readers, double timeout_s) {
    auto* writer = Writer<PubSubType>(qos);
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    eprosima::fastdds::dds::PublicationMatchedStatus status;
    while (std::chrono::steady_clock::now() < end) {
      writer->get_publication_matched_status(status);
      if (status.current_count >= readers) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }

  template <typename PubSubType, typename Idl>
  bool Write(const TopicQos& qos, Idl sample) {
    return Writer<PubSubType>(qos)->write(&sample);
  }

 private:
  DdsOptions options_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::DataWriter*> writers_;
};

}  // namespace cmap::peers::testing

// A DDS participant that writes IDL samples as given, bypassing the
// conversions: how tests impersonate a broken or hostile peer. Uses the
// internal QoS of peers/dds so it matches real peers.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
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
  // Joins `options.domain_id` with the participant name of robot `robot`
  // (and, with options.keystore, that robot's enclave).
  RawParticipant(RobotId robot, const DdsOptions& options)
      : RawParticipant(MakeParticipantQos(robot, options), options) {}
  // With a participant QoS of the test's making (a forged name, missing
  // security plugins).
  RawParticipant(const eprosima::fastdds::dds::DomainParticipantQos& qos, const DdsOptions& options)
      : options_(options) {
    namespace dds = eprosima::fastdds::dds;
    participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(options.domain_id, qos);
    if (!participant_) throw std::runtime_error("cannot create participant");
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  }
  ~RawParticipant() {
    participant_->delete_contained_entities();
    eprosima::fastdds::dds::DomainParticipantFactory::get_instance()->delete_participant(
        participant_);
  }

  // The writer of topic `qos.name`, created on first use; null when DDS
  // (e.g. access control) refuses it.
  template <typename PubSubType>
  eprosima::fastdds::dds::DataWriter* Writer(const TopicQos& qos) {
    auto it = writers_.find(qos.name);
    if (it == writers_.end()) {
      it = writers_.emplace(qos.name, publisher_->create_datawriter(Topic<PubSubType>(qos),
                                                                    MakeWriterQos(qos, options_))).first;
    }
    return it->second;
  }

  // A reader of topic `qos.name`, created on first use; null when refused.
  template <typename PubSubType>
  eprosima::fastdds::dds::DataReader* Reader(const TopicQos& qos) {
    auto it = readers_.find(qos.name);
    if (it == readers_.end()) {
      it = readers_.emplace(qos.name, subscriber_->create_datareader(Topic<PubSubType>(qos),
                                                                     MakeReaderQos(qos, options_))).first;
    }
    return it->second;
  }

  // Samples of `qos.name` from other participants this one reads within
  // `duration_s` (0 when it may not read the topic at all).
  template <typename PubSubType, typename Idl>
  int CountSamples(const TopicQos& qos, double duration_s) {
    auto* reader = Reader<PubSubType>(qos);
    if (!reader) return 0;
    int count = 0;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration_s);
    while (std::chrono::steady_clock::now() < end) {
      Idl sample;
      eprosima::fastdds::dds::SampleInfo info;
      while (reader->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
        const bool own = info.sample_identity.writer_guid().guidPrefix == participant_->guid().guidPrefix;
        if (info.valid_data && !own) ++count;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return count;
  }

  // Volatile samples reach only readers matched when they are written.
  template <typename PubSubType>
  bool WaitForReaders(const TopicQos& qos, int readers, double timeout_s) {
    auto* writer = Writer<PubSubType>(qos);
    if (!writer) return false;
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
    auto* writer = Writer<PubSubType>(qos);
    return writer && writer->write(&sample);
  }

 private:
  template <typename PubSubType>
  eprosima::fastdds::dds::Topic* Topic(const TopicQos& qos) {
    namespace dds = eprosima::fastdds::dds;
    if (auto* found = participant_->lookup_topicdescription(qos.name)) return static_cast<dds::Topic*>(found);
    dds::TypeSupport type(new PubSubType());
    type.register_type(participant_);
    return participant_->create_topic(qos.name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  }

  DdsOptions options_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, eprosima::fastdds::dds::DataWriter*> writers_;
  std::map<std::string, eprosima::fastdds::dds::DataReader*> readers_;
};

}  // namespace cmap::peers::testing

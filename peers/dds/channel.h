// One topic with its writer and reader, for one generated IDL type.
// Internal to peers/dds. Entities belong to the participant; a Channel only
// points at them and is destroyed after the participant's contained
// entities are deleted.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/common/Guid.h>

#include <string>
#include <vector>

#include "common/status.h"
#include "peers/dds/checked_type.h"
#include "peers/dds/conversions.h"
#include "peers/dds/dds_transport.h"
#include "peers/dds/neighbour_caps.h"
#include "peers/dds/qos.h"

namespace cmap::peers {

template <typename Idl, typename PubSubType>
class Channel {
 public:
  using GuidPrefix = eprosima::fastrtps::rtps::GuidPrefix_t;

  // Registers the type and creates topic, writer and reader. `listener`
  // (may be null, not owned) receives the reader's statuses in `mask`.
  // May be called again on a new participant once the old one is deleted
  // (stats and remembered samples carry over).
  Status Open(eprosima::fastdds::dds::DomainParticipant* participant,
              eprosima::fastdds::dds::Publisher* publisher,
              eprosima::fastdds::dds::Subscriber* subscriber, const TopicQos& qos,
              const DdsOptions& options,
              eprosima::fastdds::dds::DataReaderListener* listener = nullptr,
              eprosima::fastdds::dds::StatusMask mask = eprosima::fastdds::dds::StatusMask::none()) {
    namespace dds = eprosima::fastdds::dds;
    name_ = qos.name;
    dds::TypeSupport type(new CheckedType<PubSubType>());  // a malformed sample is dropped, not thrown
    if (type.register_type(participant) != ReturnCode::RETCODE_OK) {
      return Internal("cannot register the type of " + name_);
    }
    topic_ = participant->create_topic(name_, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (!topic_) return Internal("cannot create topic " + name_);
    writer_ = publisher->create_datawriter(topic_, MakeWriterQos(qos, options));
    reader_ = subscriber->create_datareader(topic_, MakeReaderQos(qos, options), listener, mask);
    if (!writer_ || !reader_) return Internal("cannot create the writer or reader of " + name_);
    return Status::Ok();
  }

  void Write(Idl sample) {
    if (writer_->write(&sample)) {
      ++stats.samples_sent;
      stats.bytes_sent += SerializedBytes(sample);
    }
    if (remember_ && newest_only_) published_.clear();
    if (remember_) published_.push_back(std::move(sample));
  }

  // Keep every sample written, for Republish(): on transient-local topics
  // the writer's history is what late readers get, and it dies with the
  // participant. newest_only: keep only the last one written (a topic with
  // one instance per writer, whose newest sample replaces the others).
  void RememberWrites(bool newest_only = false) {
    remember_ = true;
    newest_only_ = newest_only;
  }
  void Republish() {
    for (Idl sample : published_) writer_->write(&sample);
  }

  // The next sample with data not written by participant `own`; its
  // writer's participant goes to `writer`, its instance (key hash) to
  // `instance`. False when none is waiting.
  bool TakeNext(const GuidPrefix& own, Idl* sample, GuidPrefix* writer, NeighbourCaps::InstanceId* instance) {
    eprosima::fastdds::dds::SampleInfo info;
    while (reader_->take_next_sample(sample, &info) == ReturnCode::RETCODE_OK) {
      if (!info.valid_data) continue;  // an instance disposed or unregistered
      *writer = info.sample_identity.writer_guid().guidPrefix;
      for (std::size_t i = 0; i < instance->size(); ++i) (*instance)[i] = info.instance_handle.value[i];
      if (*writer == own) continue;
      return true;
    }
    return false;
  }

  const std::string& name() const { return name_; }
  TopicStats stats;

 private:
  using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;
  std::string name_;
  bool remember_ = false;
  bool newest_only_ = false;
  std::vector<Idl> published_;
  eprosima::fastdds::dds::Topic* topic_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace cmap::peers

#include "peers/ros2/ros2_participant.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <thread>

namespace cmap::peers::ros2 {
namespace {

namespace dds = eprosima::fastdds::dds;
using ReturnCode = eprosima::fastrtps::types::ReturnCode_t;

// Polls `done` every 20 ms until it holds (true) or `timeout_s` passed (false).
template <typename Done>
bool PollUntil(double timeout_s, const Done& done) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

eprosima::fastrtps::Duration_t Seconds(double s) {
  const double whole = std::floor(s);
  return {static_cast<std::int32_t>(whole),
          static_cast<std::uint32_t>(std::lround((s - whole) * 1e9))};
}

}  // namespace

StatusOr<std::unique_ptr<Ros2Participant>> Ros2Participant::Create(const std::string& name,
                                                                   const Ros2DdsOptions& options) {
  if (options.domain_id < 0 || options.domain_id > 232) {
    return InvalidArgument("DDS domain " + std::to_string(options.domain_id) +
                           " is outside 0..232");
  }
  std::unique_ptr<Ros2Participant> p(new Ros2Participant());
  p->participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(
      options.domain_id, MakeRos2ParticipantQos(name, options.loopback_only));
  if (!p->participant_)
    return Internal("cannot join DDS domain " + std::to_string(options.domain_id));
  p->publisher_ = p->participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  if (!p->publisher_) return Internal("cannot create a DDS publisher");
  p->subscriber_ = p->participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (!p->subscriber_) return Internal("cannot create a DDS subscriber");
  return p;
}

Ros2Participant::~Ros2Participant() {
  if (!participant_) return;
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

StatusOr<dds::Topic*> Ros2Participant::FindOrCreateTopic(dds::TypeSupport type,
                                                         const std::string& topic_name) {
  // Registered once per participant: a second TypeSupport of one name may be refused.
  if (participant_->find_type(type.get_type_name()).empty() &&
      type.register_type(participant_) != ReturnCode::RETCODE_OK) {
    return Internal("cannot register the type of " + topic_name);
  }
  if (dds::TopicDescription* existing = participant_->lookup_topicdescription(topic_name)) {
    if (auto* topic = dynamic_cast<dds::Topic*>(existing)) return topic;
  }
  dds::Topic* topic =
      participant_->create_topic(topic_name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  if (!topic) return Internal("cannot create topic " + topic_name);
  return topic;
}

StatusOr<dds::DataWriter*> Ros2Participant::CreateWriter(dds::TypeSupport type,
                                                         const std::string& topic_name,
                                                         const Ros2TopicQos& qos) {
  const StatusOr<dds::Topic*> topic = FindOrCreateTopic(type, topic_name);
  if (!topic.ok()) return topic.status();
  dds::DataWriter* writer = publisher_->create_datawriter(*topic, MakeRos2WriterQos(qos));
  if (!writer) return Internal("cannot create the writer of " + topic_name);
  return writer;
}

StatusOr<dds::DataReader*> Ros2Participant::CreateReader(dds::TypeSupport type,
                                                         const std::string& topic_name,
                                                         const Ros2TopicQos& qos,
                                                         dds::DataReaderListener* listener) {
  const StatusOr<dds::Topic*> topic = FindOrCreateTopic(type, topic_name);
  if (!topic.ok()) return topic.status();
  dds::DataReader* reader =
      subscriber_->create_datareader(*topic, MakeRos2ReaderQos(qos), listener);
  if (!reader) return Internal("cannot create the reader of " + topic_name);
  return reader;
}

bool WaitForReaders(std::initializer_list<dds::DataWriter*> writers, int readers,
                    double timeout_s) {
  return PollUntil(timeout_s, [&] {
    return std::all_of(writers.begin(), writers.end(), [&](dds::DataWriter* writer) {
      dds::PublicationMatchedStatus status;
      writer->get_publication_matched_status(status);
      return status.current_count >= readers;
    });
  });
}

bool WaitForWriters(std::initializer_list<dds::DataReader*> readers, double timeout_s) {
  return PollUntil(timeout_s, [&] {
    return std::all_of(readers.begin(), readers.end(), [](dds::DataReader* reader) {
      dds::SubscriptionMatchedStatus status;
      reader->get_subscription_matched_status(status);
      return status.current_count >= 1;
    });
  });
}

bool WaitForAcknowledgments(std::initializer_list<dds::DataWriter*> writers, double timeout_s) {
  bool all = true;
  for (dds::DataWriter* writer : writers) {
    all = writer->wait_for_acknowledgments(Seconds(timeout_s)) == ReturnCode::RETCODE_OK && all;
  }
  return all;
}

}  // namespace cmap::peers::ros2

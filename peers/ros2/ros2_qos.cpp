#include "peers/ros2/ros2_qos.h"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>

#include <memory>

namespace cmap::peers::ros2 {
namespace {

namespace dds = eprosima::fastdds::dds;

template <typename Qos>
void ApplyTopic(const Ros2TopicQos& topic, Qos* qos) {
  qos->reliability().kind = topic.best_effort ? dds::BEST_EFFORT_RELIABILITY_QOS : dds::RELIABLE_RELIABILITY_QOS;
  qos->durability().kind =
      topic.transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  qos->history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos->history().depth = topic.depth;
  qos->endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
}

}  // namespace

dds::DomainParticipantQos MakeRos2ParticipantQos(const std::string& name, bool loopback_only) {
  dds::DomainParticipantQos qos;
  qos.name(name);
  if (loopback_only) {
    qos.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    qos.transport().user_transports.push_back(udp);
  }
  return qos;
}

dds::DataWriterQos MakeRos2WriterQos(const Ros2TopicQos& topic) {
  dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
  ApplyTopic(topic, &qos);
  qos.publish_mode().kind = dds::ASYNCHRONOUS_PUBLISH_MODE;
  return qos;
}

dds::DataReaderQos MakeRos2ReaderQos(const Ros2TopicQos& topic) {
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  ApplyTopic(topic, &qos);
  return qos;
}

}  // namespace cmap::peers::ros2

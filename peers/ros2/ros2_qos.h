// Fast DDS QoS for the ROS 2 topics of topics.h. Internal to peers/ros2.
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <string>

#include "peers/ros2/topics.h"

namespace cmap::peers::ros2 {

// Named `name`; loopback_only: UDPv4 on 127.0.0.1 only, else the builtin transports.
eprosima::fastdds::dds::DomainParticipantQos MakeRos2ParticipantQos(const std::string& name,
                                                                    bool loopback_only);
// Reliable, durability and keep-last depth from `topic`, asynchronous publication, and
// reallocating history (a cloud is far larger than fastddsgen's preallocated bound).
eprosima::fastdds::dds::DataWriterQos MakeRos2WriterQos(const Ros2TopicQos& topic);
eprosima::fastdds::dds::DataReaderQos MakeRos2ReaderQos(const Ros2TopicQos& topic);

}  // namespace cmap::peers::ros2

// The QoS of each CMAP topic and of the participant. Internal to peers/dds.
// docs/ARCHITECTURE.md ("DDS topics and QoS") documents the same table;
// change both together.
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <string>
#include <vector>

#include "graph/key.h"
#include "peers/dds/dds_options.h"

namespace cmap::peers {

struct TopicQos {
  const char* name;
  // true: transient-local durability, the writer keeps the newest sample
  // of every instance for late joiners. false: volatile.
  bool durable;
  // Keep-last depth per instance.
  int depth;
  // AUTOMATIC liveliness with DdsOptions::liveliness_lease_s; else infinite.
  bool liveliness;
  // Instances a reader holds at most (0: unlimited): the last bound on what
  // writers flooding new instances cost, under the per-neighbour caps.
  int max_instances = 0;
};

TopicQos RotationEstimatesQos(const DdsOptions& options);
TopicQos PoseUpdatesQos(const DdsOptions& options);
TopicQos PoseEstimatesQos(const DdsOptions& options);
TopicQos PeerStatusQos(const DdsOptions& options);
TopicQos CoarseContributionsQos(const DdsOptions& options);
TopicQos LandmarksQos();
TopicQos SeparatorsQos();
TopicQos SightingsQos();
TopicQos MapChunksQos();
TopicQos MapTrajectoriesQos();
TopicQos OdometryChainsQos();
// The name of every topic above: what a robot's permissions must grant.
// DdsTransport refuses to open when its topics and this list differ.
std::vector<std::string> AllTopicNames();

// The participant of robot `robot`: named ParticipantName(robot), leases
// and transports from `options`.
eprosima::fastdds::dds::DomainParticipantQos MakeParticipantQos(RobotId robot,
                                                                const DdsOptions& options);
std::string ParticipantName(RobotId robot);
// The robot a participant name denotes, or -1 for a name no peer uses.
RobotId RobotFromParticipantName(const std::string& name);

// Every topic is reliable, keep-last; readers hold topic.max_instances
// instances at most (each sender/destination pair or keyframe is one).
eprosima::fastdds::dds::DataWriterQos MakeWriterQos(const TopicQos& topic,
                                                    const DdsOptions& options);
eprosima::fastdds::dds::DataReaderQos MakeReaderQos(const TopicQos& topic,
                                                    const DdsOptions& options);

}  // namespace cmap::peers

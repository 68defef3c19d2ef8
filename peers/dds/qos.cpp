#include "peers/dds/qos.h"

#include "peers/dds/security.h"

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <charconv>
#include <cmath>
#include <memory>

namespace cmap::peers {
namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;

constexpr const char* kParticipantPrefix = "cmap-peer/";

Duration_t Seconds(double s) {
  const double whole = std::floor(s);
  return Duration_t(static_cast<std::int32_t>(whole),
                    static_cast<std::uint32_t>(std::lround((s - whole) * 1e9)));
}

// Realloc memory mode: estimate messages grow with the number of separator
// vertices, beyond the 100-element bound fastddsgen assumes for unbounded
// sequences when it preallocates.
template <typename Qos>
void ApplyCommon(const TopicQos& topic, const DdsOptions& options, Qos* qos) {
  qos->reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
  qos->durability().kind =
      topic.durable ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  qos->history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos->history().depth = topic.depth;
  qos->resource_limits().max_instances = 0;  // 0: unlimited
  qos->resource_limits().max_samples = 0;
  qos->resource_limits().max_samples_per_instance = topic.depth;
  if (topic.liveliness) {
    qos->liveliness().kind = dds::AUTOMATIC_LIVELINESS_QOS;
    qos->liveliness().lease_duration = Seconds(options.liveliness_lease_s);
    // Assert well within the lease so one late announcement is not a death.
    qos->liveliness().announcement_period = Seconds(options.liveliness_lease_s / 4.0);
  }
  qos->endpoint().history_memory_policy =
      eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
}

}  // namespace

TopicQos RotationEstimatesQos(const DdsOptions& o) {
  return {"cmap/rotation_estimates", false, o.consensus_history_depth, true};
}
TopicQos PoseUpdatesQos(const DdsOptions& o) {
  return {"cmap/pose_updates", false, o.consensus_history_depth, true};
}
TopicQos PoseEstimatesQos(const DdsOptions& o) {
  return {"cmap/pose_estimates", false, o.consensus_history_depth, true};
}
TopicQos PeerStatusQos(const DdsOptions& o) {
  return {"cmap/peer_status", false, o.consensus_history_depth, true};
}
TopicQos CoarseContributionsQos(const DdsOptions& o) {
  return {"cmap/coarse_contributions", false, o.consensus_history_depth, true};
}
TopicQos LandmarksQos() { return {"cmap/landmarks", true, 1, false}; }
TopicQos SeparatorsQos() { return {"cmap/separators", true, 1, false}; }
TopicQos SightingsQos() { return {"cmap/sightings", true, 1, false}; }
TopicQos MapChunksQos() { return {"cmap/map_chunks", true, 1, false}; }
// Keep-last 1 per robot: a late joiner needs only the newest poses.
TopicQos MapTrajectoriesQos() { return {"cmap/map_trajectories", true, 1, false}; }
// Keep-last 1 per robot: a chain only grows, the newest holds the older.
TopicQos OdometryChainsQos() { return {"cmap/odometry_chains", true, 1, false}; }

std::vector<std::string> AllTopicNames() {
  const DdsOptions any;
  std::vector<std::string> names;
  for (const TopicQos& t : {RotationEstimatesQos(any), PoseUpdatesQos(any), PoseEstimatesQos(any),
                            PeerStatusQos(any), CoarseContributionsQos(any), LandmarksQos(), SeparatorsQos(),
                            SightingsQos(), MapChunksQos(), MapTrajectoriesQos(), OdometryChainsQos()}) {
    names.emplace_back(t.name);
  }
  return names;
}

std::string ParticipantName(RobotId robot) { return kParticipantPrefix + std::to_string(robot); }

RobotId RobotFromParticipantName(const std::string& name) {
  const std::string prefix = kParticipantPrefix;
  if (name.rfind(prefix, 0) != 0) return -1;
  RobotId robot = -1;
  const char* begin = name.data() + prefix.size();
  const char* end = name.data() + name.size();
  const auto [ptr, ec] = std::from_chars(begin, end, robot);
  if (ec != std::errc() || ptr != end || robot < 0 || robot >= kMaxRobots) return -1;
  return robot;
}

dds::DomainParticipantQos MakeParticipantQos(RobotId robot, const DdsOptions& options) {
  dds::DomainParticipantQos qos;
  qos.name(ParticipantName(robot));
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  discovery.leaseDuration = Seconds(options.participant_lease_s);
  discovery.leaseDuration_announcementperiod = Seconds(options.participant_announcement_s);
  if (options.loopback_only || !options.interface_address.empty()) {
    qos.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back(options.loopback_only ? "127.0.0.1" : options.interface_address);
    qos.transport().user_transports.push_back(udp);
  }
  // Port 0: Fast DDS tries the discovery ports of the host's first
  // participants (its initial-peers range) on that address.
  for (const std::string& peer : options.initial_peers) {
    eprosima::fastrtps::rtps::Locator_t locator;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, peer);
    locator.port = 0;
    qos.wire_protocol().builtin.initialPeersList.push_back(locator);
  }
  if (!options.keystore.empty()) AddSecurityProperties(options.keystore, robot, &qos);
  return qos;
}

dds::DataWriterQos MakeWriterQos(const TopicQos& topic, const DdsOptions& options) {
  dds::DataWriterQos qos = dds::DATAWRITER_QOS_DEFAULT;
  ApplyCommon(topic, options, &qos);
  qos.reliable_writer_qos().times.heartbeatPeriod = Seconds(options.heartbeat_period_s);
  return qos;
}

dds::DataReaderQos MakeReaderQos(const TopicQos& topic, const DdsOptions& options) {
  dds::DataReaderQos qos = dds::DATAREADER_QOS_DEFAULT;
  ApplyCommon(topic, options, &qos);
  if (topic.max_instances > 0) {
    qos.resource_limits().max_instances = topic.max_instances;
    qos.resource_limits().max_samples = topic.max_instances * topic.depth;
  }
  return qos;
}

}  // namespace cmap::peers

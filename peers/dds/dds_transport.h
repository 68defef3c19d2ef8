// DdsTransport: consensus::Transport on eProsima Fast DDS, plus the mapping
// topics (landmark summaries, separators, map chunks, map trajectories) a
// peer shares.
//
// One DomainParticipant per peer (named "cmap-peer/<robot>"), one topic per
// message type in DdsOptions::domain_id, QoS per topic as in qos.h and
// docs/ARCHITECTURE.md. Send() and Broadcast() write to the message's topic
// with a destination key; every peer reads every topic and keeps what is
// addressed to it. LiveRobots() is this robot plus every robot with a
// matched peer-status writer whose liveliness lease (1 s by default) holds.
//
// Every received sample is validated (conversions.h) before it is returned;
// a bad one is counted per topic in stats(), logged once per topic, and
// dropped. So is a sample whose writer belongs to no participant named
// "cmap-peer/<robot>" (unknown_writer) or to another robot than the one the
// sample claims (forged_sender). Without DDS Security the participant name
// is the only identity, so anyone on the domain can still claim a robot's
// name, but not write under another's. With DdsOptions::keystore, Fast DDS
// matches only participants certified and permitted by the keystore's CAs
// (refusals counted as dds/unauthenticated_participant), and a name counts
// only when the participant's certificate is that robot's (security.h);
// samples of a participant failing that are dropped as `impostor`.
// Samples from this peer's own participant are skipped silently.
//
// The public interface carries no DDS type. Not thread-safe: one thread
// calls every method (Fast DDS's own threads only update the live set).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "common/status.h"
#include "consensus/transport.h"
#include "map/map_chunk.h"
#include "matching/types.h"
#include "peers/dds/dds_options.h"
#include "mapping/sighting.h"
#include "peers/dds/samples.h"

namespace cmap::peers {

// Traffic on one topic as this peer saw it. Bytes are serialised sample
// sizes (CDR payload + encapsulation), without RTPS and UDP headers.
struct TopicStats {
  std::uint64_t samples_sent = 0;
  std::uint64_t bytes_sent = 0;
  std::uint64_t samples_received = 0;  // valid samples addressed to this peer
  std::uint64_t bytes_received = 0;
  std::uint64_t samples_rejected = 0;  // failed validation, dropped
};

class DdsTransport : public consensus::Transport {
 public:
  // Joins the domain as robot `self`. `team` is the set of robots whose
  // samples are accepted (empty: any robot a key can encode). Fails when the
  // options are invalid or Fast DDS cannot create an entity (e.g. the
  // domain's ports are unavailable).
  static StatusOr<std::unique_ptr<DdsTransport>> Create(RobotId self, std::set<RobotId> team,
                                                        const DdsOptions& options);
  ~DdsTransport() override;
  DdsTransport(const DdsTransport&) = delete;
  DdsTransport& operator=(const DdsTransport&) = delete;

  // consensus::Transport. Writes never block: keep-last history replaces
  // the oldest unacknowledged snapshot.
  void Send(RobotId to, const consensus::Message& message) override;
  void Broadcast(const consensus::Message& message) override;
  std::optional<consensus::Message> Receive() override;
  std::vector<RobotId> LiveRobots() const override;

  // Mapping topics. Publish* keep the newest sample per identity (a
  // separator's two poses, a keyframe, a chunk) for peers that join later.
  // Take* return every valid sample received since the last call.
  void PublishSeparator(const SeparatorSample& separator);
  std::vector<SeparatorSample> TakeSeparators();
  // Detections composed by their observers (mapping/sighting.h), durable:
  // each target completes those of it into separators.
  void PublishSighting(const mapping::Sighting& sighting);
  std::vector<mapping::Sighting> TakeSightings();
  void PublishLandmarks(const matching::LandmarkSummary& summary);
  std::vector<matching::LandmarkSummary> TakeLandmarks();
  void PublishMapChunk(const map::MapChunk& chunk);
  std::vector<map::MapChunk> TakeMapChunks();
  // One instance per robot: the newest replaces the previous one, also in
  // what Rejoin writes again.
  void PublishMapTrajectory(const MapTrajectory& trajectory);
  std::vector<MapTrajectory> TakeMapTrajectories();
  // Odometry chains for the separators' consistency test, one instance per
  // robot (the newest replaces the previous one).
  void PublishOdometryChain(const OdometryChainSample& chain);
  std::vector<OdometryChainSample> TakeOdometryChains();

  // A separator or chain exactly as every receiver will hold it (quaternion
  // normalised, information rebuilt from its upper triangle). A robot runs
  // its consistency test on these forms of its own data, so that it and its
  // neighbours compute on bit-identical numbers. Invalid input comes back
  // as given.
  static PoseConstraint AsReceived(const PoseConstraint& separator);
  static outliers::TrajectoryChain AsReceived(const outliers::TrajectoryChain& chain);

  // Leaves the domain and joins it again with a new participant, then
  // writes again every separator, landmark summary and map chunk published
  // so far. For a peer that was stopped (SIGSTOP, a frozen computer) for
  // longer than the participant lease: the peers whose lease on it expired
  // rediscover its participant, but it never dropped theirs and so never
  // announces its endpoints again (eProsima/Fast-DDS#155, #457), and the two
  // sides stay deaf to each other. A new participant is discovered from
  // scratch by everyone. Consensus messages not yet taken are lost.
  Status Rejoin();

  RobotId self() const;
  // The name of every topic a peer reads and writes: what a robot's DDS
  // Security permissions must grant.
  static std::vector<std::string> TopicNames();
  // Per topic name ("cmap/peer_status", ...).
  std::map<std::string, TopicStats> stats() const;
  std::uint64_t samples_rejected() const;
  // Samples dropped because their robot went over a per-neighbour cap
  // (DdsOptions::max_instances_per_neighbour, max_bytes_per_s_per_neighbour),
  // by "<topic>/robot<n>"; also counted in rejections_by_reason as
  // cap_instances or cap_bytes_per_s.
  const std::map<std::string, std::uint64_t>& caps_hit() const;
  // Rejections by "<topic>/<reason>" (RejectionLog::by_reason).
  std::map<std::string, std::uint64_t> rejections_by_reason() const;

 private:
  struct Impl;
  explicit DdsTransport(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace cmap::peers

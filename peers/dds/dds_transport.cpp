#include "peers/dds/dds_transport.h"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <fmt/format.h>
#include <fmt/ostream.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>

#include <array>

#include "ConsensusPubSubTypes.h"
#include "MappingPubSubTypes.h"
#include "peers/dds/channel.h"
#include "peers/dds/live_set.h"
#include "peers/dds/neighbour_caps.h"
#include "peers/dds/rejection_log.h"
#include "peers/dds/security.h"

namespace cmap::peers {
namespace {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::GuidPrefix_t;
using eprosima::fastrtps::rtps::iHandle2GUID;
using eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;

// Feeds participant discovery into the live set; counts participants DDS
// Security refused.
class ParticipantListener : public dds::DomainParticipantListener {
 public:
  explicit ParticipantListener(LiveSet* live) : live_(live) {}
  void onParticipantAuthentication(dds::DomainParticipant*,
                                   eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::ParticipantAuthenticationInfo::UNAUTHORIZED_PARTICIPANT) return;
    if (unauthenticated_.fetch_add(1) == 0) {
      spdlog::warn("DDS Security refused participant {}: no certificate of this keystore's identity CA, "
                   "revoked, expired, or no valid permissions (later refusals are only counted)",
                   fmt::streamed(info.guid.guidPrefix));
    }
  }
  std::uint64_t unauthenticated() const { return unauthenticated_.load(); }
  void on_participant_discovery(dds::DomainParticipant*, ParticipantDiscoveryInfo&& info) override {
    const auto& prefix = info.info.m_guid.guidPrefix;
    switch (info.status) {
      case ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT:
        live_->ParticipantDiscovered(prefix, info.info.m_participantName.to_string());
        break;
      case ParticipantDiscoveryInfo::REMOVED_PARTICIPANT:
      case ParticipantDiscoveryInfo::DROPPED_PARTICIPANT:
        live_->ParticipantRemoved(prefix);
        break;
      default:
        break;
    }
  }

 private:
  LiveSet* live_;
  std::atomic<std::uint64_t> unauthenticated_{0};
};

// Feeds the peer-status writers' matching and liveliness into the live set.
class StatusReaderListener : public dds::DataReaderListener {
 public:
  explicit StatusReaderListener(LiveSet* live) : live_(live) {}
  void on_subscription_matched(dds::DataReader*,
                               const dds::SubscriptionMatchedStatus& status) override {
    if (status.current_count_change == 0) return;
    live_->WriterMatched(iHandle2GUID(status.last_publication_handle),
                         status.current_count_change > 0);
  }
  void on_liveliness_changed(dds::DataReader*,
                             const dds::LivelinessChangedStatus& status) override {
    if (status.alive_count_change > 0) {
      live_->WriterLiveliness(iHandle2GUID(status.last_publication_handle), true);
    } else if (status.not_alive_count_change > 0) {
      live_->WriterLiveliness(iHandle2GUID(status.last_publication_handle), false);
    }
  }

 private:
  LiveSet* live_;
};

// Consensus messages are addressed, sightings are for their target; other
// mapping samples are for everyone.
template <typename T>
bool AddressedTo(const T& sample, RobotId self) {
  if constexpr (requires { sample.destination(); }) {
    return sample.destination() == idl::kBroadcast || sample.destination() == self;
  } else if constexpr (requires { sample.target(); }) {
    return sample.target() == self;
  } else {
    return true;
  }
}

// The robot a sample says it comes from.
int ClaimedRobot(const idl::RotationEstimates& m) { return m.sender(); }
int ClaimedRobot(const idl::PoseUpdates& m) { return m.sender(); }
int ClaimedRobot(const idl::PoseEstimates& m) { return m.sender(); }
int ClaimedRobot(const idl::PeerStatus& m) { return m.sender(); }
int ClaimedRobot(const idl::CoarseContributions& m) { return m.sender(); }
int ClaimedRobot(const idl::SeparatorConstraint& s) { return s.publisher(); }
int ClaimedRobot(const idl::LandmarkSummary& s) { return s.robot(); }
int ClaimedRobot(const idl::Sighting& s) { return s.observer(); }
int ClaimedRobot(const idl::MapChunk& c) { return c.robot(); }
int ClaimedRobot(const idl::MapTrajectory& t) { return t.robot(); }
int ClaimedRobot(const idl::OdometryChain& c) { return c.robot(); }

double NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The most instances a reader holds: every known robot (and one more, a
// stranger, whose samples are then refused) times the per-neighbour cap on
// mapping topics; every (sender, destination) pair on consensus topics.
TopicQos Limited(TopicQos topic, const ValidationContext& context, const DdsOptions& options) {
  const int robots = (context.known_robots.empty() ? kMaxRobots : static_cast<int>(context.known_robots.size())) + 1;
  topic.max_instances = topic.durable ? robots * options.max_instances_per_neighbour : robots * (robots + 1);
  return topic;
}

LiveSet::CertifiedCheck CertifiedCheckOf(const std::optional<CertifiedPrefixes>& certified) {
  if (!certified) return {};
  return [&certified](const GuidPrefix_t& participant, RobotId robot) {
    return certified->Matches(participant, robot);
  };
}

}  // namespace

struct DdsTransport::Impl {
  Impl(RobotId self, std::set<RobotId> team, const DdsOptions& options,
       std::optional<CertifiedPrefixes> certified)
      : options(options),
        certified(std::move(certified)),
        live(self, CertifiedCheckOf(this->certified)),
        participant_listener(&live),
        status_listener(&live),
        caps({options.max_instances_per_neighbour, options.max_bytes_per_s_per_neighbour}) {
    context.self = self;
    context.known_robots = std::move(team);
  }
  ~Impl() { Close(); }
  void Close() {
    if (!participant) return;
    participant->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
    participant = nullptr;
  }

  Status Open();
  template <typename Plain, typename Idl, typename PubSub>
  std::optional<Plain> TakeValid(Channel<Idl, PubSub>& channel);
  std::optional<consensus::Message> TakeConsensus(int channel);
  void Write(std::uint16_t destination, const consensus::Message& message);

  DdsOptions options;
  ValidationContext context;
  const std::optional<CertifiedPrefixes> certified;  // with DDS Security only
  LiveSet live;
  ParticipantListener participant_listener;
  StatusReaderListener status_listener;
  RejectionLog rejections;
  NeighbourCaps caps;
  dds::DomainParticipant* participant = nullptr;
  GuidPrefix_t own_prefix;
  Channel<idl::RotationEstimates, idl::RotationEstimatesPubSubType> rotations;
  Channel<idl::PoseUpdates, idl::PoseUpdatesPubSubType> updates;
  Channel<idl::PoseEstimates, idl::PoseEstimatesPubSubType> estimates;
  Channel<idl::PeerStatus, idl::PeerStatusPubSubType> status;
  Channel<idl::CoarseContributions, idl::CoarseContributionsPubSubType> coarse;
  Channel<idl::SeparatorConstraint, idl::SeparatorConstraintPubSubType> separators;
  Channel<idl::Sighting, idl::SightingPubSubType> sightings;
  Channel<idl::LandmarkSummary, idl::LandmarkSummaryPubSubType> landmarks;
  Channel<idl::MapChunk, idl::MapChunkPubSubType> chunks;
  Channel<idl::MapTrajectory, idl::MapTrajectoryPubSubType> trajectories;
  Channel<idl::OdometryChain, idl::OdometryChainPubSubType> chains;
  int next_consensus_channel = 0;  // round robin, so no topic starves the others
};

Status DdsTransport::Impl::Open() {
  participant = dds::DomainParticipantFactory::get_instance()->create_participant(
      options.domain_id, MakeParticipantQos(context.self, options), &participant_listener,
      dds::StatusMask::none());
  if (!participant && !options.keystore.empty()) {
    return Internal(fmt::format("cannot join DDS domain {} with DDS Security (keystore {}): the "
                                "security plugins refused this robot's enclave; Fast DDS's log says why",
                                options.domain_id, options.keystore));
  }
  if (!participant) return Internal(fmt::format("cannot join DDS domain {}", options.domain_id));
  own_prefix = participant->guid().guidPrefix;
  dds::Publisher* pub = participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  dds::Subscriber* sub = participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (!pub || !sub) return Internal("cannot create the DDS publisher or subscriber");
  const dds::StatusMask status_mask =
      dds::StatusMask::subscription_matched() << dds::StatusMask::liveliness_changed();
  // The permissions a keystore grants come from AllTopicNames(); every topic
  // opened here is checked against that list, so the two cannot drift apart.
  std::vector<std::string> opened;
  auto limited = [this, &opened](TopicQos topic) {
    opened.emplace_back(topic.name);
    return Limited(topic, context, options);
  };
  CMAP_RETURN_IF_ERROR(rotations.Open(participant, pub, sub, limited(RotationEstimatesQos(options)), options));
  CMAP_RETURN_IF_ERROR(updates.Open(participant, pub, sub, limited(PoseUpdatesQos(options)), options));
  CMAP_RETURN_IF_ERROR(estimates.Open(participant, pub, sub, limited(PoseEstimatesQos(options)), options));
  CMAP_RETURN_IF_ERROR(status.Open(participant, pub, sub, limited(PeerStatusQos(options)), options,
                                   &status_listener, status_mask));
  CMAP_RETURN_IF_ERROR(coarse.Open(participant, pub, sub, limited(CoarseContributionsQos(options)), options));
  CMAP_RETURN_IF_ERROR(separators.Open(participant, pub, sub, limited(SeparatorsQos()), options));
  CMAP_RETURN_IF_ERROR(sightings.Open(participant, pub, sub, limited(SightingsQos()), options));
  CMAP_RETURN_IF_ERROR(landmarks.Open(participant, pub, sub, limited(LandmarksQos()), options));
  CMAP_RETURN_IF_ERROR(chunks.Open(participant, pub, sub, limited(MapChunksQos()), options));
  CMAP_RETURN_IF_ERROR(trajectories.Open(participant, pub, sub, limited(MapTrajectoriesQos()), options));
  CMAP_RETURN_IF_ERROR(chains.Open(participant, pub, sub, limited(OdometryChainsQos()), options));
  std::vector<std::string> listed = AllTopicNames();
  std::sort(opened.begin(), opened.end());
  std::sort(listed.begin(), listed.end());
  if (opened != listed) {
    return Internal(fmt::format("topics opened [{}] differ from AllTopicNames() [{}]", fmt::join(opened, ", "),
                                fmt::join(listed, ", ")));
  }
  return Status::Ok();
}

// The next sample on `channel` that is addressed to this peer and valid;
// invalid ones are counted and logged once per topic on the way.
template <typename Plain, typename Idl, typename PubSub>
std::optional<Plain> DdsTransport::Impl::TakeValid(Channel<Idl, PubSub>& channel) {
  Idl sample;
  GuidPrefix_t writer;
  NeighbourCaps::InstanceId instance;
  while (channel.TakeNext(own_prefix, &sample, &writer, &instance)) {
    if (!AddressedTo(sample, context.self)) continue;
    const RobotId writer_robot = live.RobotOf(writer);
    const std::string origin =
        writer_robot >= 0 ? fmt::format("robot {}", writer_robot) : "an unnamed participant";
    auto plain = FromIdl(sample, context);
    Status why = plain.status();
    // Without DDS Security a participant's name is all that ties a writer
    // to a robot: a writer of no cmap-peer participant, or one claiming
    // another robot's samples, is refused.
    if (why.ok() && writer_robot < 0 && live.IsImpostor(writer)) {
      why = InvalidArgument("impostor: its participant is named after a robot whose certificate it lacks");
    } else if (why.ok() && writer_robot < 0) {
      why = InvalidArgument("unknown_writer: its participant is not named cmap-peer/<robot>");
    } else if (why.ok() && writer_robot != ClaimedRobot(sample)) {
      why = InvalidArgument(fmt::format("forged_sender: robot {}'s writer claims robot {}", writer_robot,
                                        ClaimedRobot(sample)));
    }
    std::string cap;
    if (why.ok() && !caps.Admit(channel.name(), writer_robot, instance, SerializedBytes(sample), NowSeconds(), &cap)) {
      why = InvalidArgument(cap + ": over this robot's budget (dds.max_instances_per_neighbour, "
                                  "dds.max_bytes_per_s_per_neighbour)");
    }
    if (!why.ok()) {
      ++channel.stats.samples_rejected;
      rejections.Reject(channel.name(), origin, why);
      continue;
    }
    ++channel.stats.samples_received;
    channel.stats.bytes_received += SerializedBytes(sample);
    return std::move(plain).value();
  }
  return std::nullopt;
}

std::optional<consensus::Message> DdsTransport::Impl::TakeConsensus(int channel) {
  auto wrap = [](auto value) -> std::optional<consensus::Message> {
    if (!value) return std::nullopt;
    return consensus::Message(std::move(*value));
  };
  switch (channel) {
    case 0: return wrap(TakeValid<consensus::RotationEstimates>(rotations));
    case 1: return wrap(TakeValid<consensus::PoseUpdates>(updates));
    case 2: return wrap(TakeValid<consensus::PoseEstimates>(estimates));
    case 3: return wrap(TakeValid<consensus::PeerStatus>(status));
    default: return wrap(TakeValid<consensus::CoarseContribution>(coarse));
  }
}

void DdsTransport::Impl::Write(std::uint16_t destination, const consensus::Message& message) {
  std::visit(
      [&](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, consensus::RotationEstimates>) {
          rotations.Write(ToIdl(m, destination));
        } else if constexpr (std::is_same_v<T, consensus::PoseUpdates>) {
          updates.Write(ToIdl(m, destination));
        } else if constexpr (std::is_same_v<T, consensus::PoseEstimates>) {
          estimates.Write(ToIdl(m, destination));
        } else if constexpr (std::is_same_v<T, consensus::PeerStatus>) {
          status.Write(ToIdl(m, destination));
        } else {
          static_assert(std::is_same_v<T, consensus::CoarseContribution>);
          coarse.Write(ToIdl(m, destination));
        }
      },
      message);
}

DdsTransport::DdsTransport(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DdsTransport::~DdsTransport() = default;

StatusOr<std::unique_ptr<DdsTransport>> DdsTransport::Create(RobotId self, std::set<RobotId> team,
                                                             const DdsOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument("DDS options: " + why);
  if (self < 0 || self >= kMaxRobots) return InvalidArgument(fmt::format("robot id {}", self));
  std::optional<CertifiedPrefixes> certified;
  if (!options.keystore.empty()) {
    auto loaded = CertifiedPrefixes::Load(options.keystore, self);
    if (!loaded.ok()) return InvalidArgument("DDS Security: " + loaded.status().message());
    certified = std::move(loaded).value();
  }
  auto impl = std::make_unique<Impl>(self, std::move(team), options, std::move(certified));
  impl->separators.RememberWrites();
  impl->landmarks.RememberWrites();
  impl->chunks.RememberWrites();
  impl->trajectories.RememberWrites(/*newest_only=*/true);
  CMAP_RETURN_IF_ERROR(impl->Open());
  return std::unique_ptr<DdsTransport>(new DdsTransport(std::move(impl)));
}

void DdsTransport::Send(RobotId to, const consensus::Message& message) {
  if (to == impl_->context.self || to < 0 || !impl_->context.IsKnown(to)) return;
  impl_->Write(static_cast<std::uint16_t>(to), message);
}

void DdsTransport::Broadcast(const consensus::Message& message) {
  impl_->Write(idl::kBroadcast, message);
}

std::optional<consensus::Message> DdsTransport::Receive() {
  for (int i = 0; i < consensus::kNumMessageTypes; ++i) {
    const int channel = (impl_->next_consensus_channel + i) % consensus::kNumMessageTypes;
    if (auto message = impl_->TakeConsensus(channel)) {
      impl_->next_consensus_channel = (channel + 1) % consensus::kNumMessageTypes;
      return message;
    }
  }
  return std::nullopt;
}

std::vector<RobotId> DdsTransport::LiveRobots() const {
  const std::set<RobotId> robots = impl_->live.Robots();
  std::vector<RobotId> out;
  for (RobotId r : robots) {
    if (impl_->context.IsKnown(r) || r == impl_->context.self) out.push_back(r);
  }
  return out;
}

void DdsTransport::PublishSeparator(const SeparatorSample& separator) {
  impl_->separators.Write(ToIdl(separator));
}
void DdsTransport::PublishSighting(const mapping::Sighting& sighting) {
  impl_->sightings.Write(ToIdl(sighting));
}
void DdsTransport::PublishLandmarks(const matching::LandmarkSummary& summary) {
  impl_->landmarks.Write(ToIdl(summary));
}
void DdsTransport::PublishMapChunk(const map::MapChunk& chunk) { impl_->chunks.Write(ToIdl(chunk)); }
void DdsTransport::PublishMapTrajectory(const MapTrajectory& trajectory) {
  impl_->trajectories.Write(ToIdl(trajectory));
}

void DdsTransport::PublishOdometryChain(const OdometryChainSample& chain) { impl_->chains.Write(ToIdl(chain)); }

namespace {
template <typename Plain, typename Take>
std::vector<Plain> TakeAll(Take take) {
  std::vector<Plain> out;
  while (auto sample = take()) out.push_back(std::move(*sample));
  return out;
}
}  // namespace

std::vector<SeparatorSample> DdsTransport::TakeSeparators() {
  return TakeAll<SeparatorSample>([this] { return impl_->TakeValid<SeparatorSample>(impl_->separators); });
}
std::vector<mapping::Sighting> DdsTransport::TakeSightings() {
  return TakeAll<mapping::Sighting>([this] { return impl_->TakeValid<mapping::Sighting>(impl_->sightings); });
}
std::vector<matching::LandmarkSummary> DdsTransport::TakeLandmarks() {
  return TakeAll<matching::LandmarkSummary>([this] { return impl_->TakeValid<matching::LandmarkSummary>(impl_->landmarks); });
}
std::vector<map::MapChunk> DdsTransport::TakeMapChunks() {
  return TakeAll<map::MapChunk>([this] { return impl_->TakeValid<map::MapChunk>(impl_->chunks); });
}
std::vector<MapTrajectory> DdsTransport::TakeMapTrajectories() {
  return TakeAll<MapTrajectory>([this] { return impl_->TakeValid<MapTrajectory>(impl_->trajectories); });
}

std::vector<OdometryChainSample> DdsTransport::TakeOdometryChains() {
  return TakeAll<OdometryChainSample>([this] { return impl_->TakeValid<OdometryChainSample>(impl_->chains); });
}

// Through the wire types and back, with a context that knows every robot:
// the values a receiver's FromIdl gives, bit for bit.
PoseConstraint DdsTransport::AsReceived(const PoseConstraint& separator) {
  const ValidationContext any;
  const RobotId publisher = KeyRobot(separator.from).value_or(0);
  auto back = FromIdl(ToIdl(SeparatorSample{separator, publisher, SeparatorOrigin::kGiven, 1.0f}), any);
  return back.ok() ? back->constraint : separator;
}

outliers::TrajectoryChain DdsTransport::AsReceived(const outliers::TrajectoryChain& chain) {
  const ValidationContext any;
  auto back = FromIdl(ToIdl(OdometryChainSample{chain, 1, 0}), any);
  return back.ok() ? back->chain : chain;
}

Status DdsTransport::Rejoin() {
  impl_->Close();
  impl_->live.Clear();
  CMAP_RETURN_IF_ERROR(impl_->Open());
  impl_->separators.Republish();
  impl_->landmarks.Republish();
  impl_->chunks.Republish();
  impl_->trajectories.Republish();
  impl_->chains.Republish();
  return Status::Ok();
}

RobotId DdsTransport::self() const { return impl_->context.self; }

std::vector<std::string> DdsTransport::TopicNames() { return AllTopicNames(); }

std::map<std::string, TopicStats> DdsTransport::stats() const {
  const Impl& i = *impl_;
  return {{i.rotations.name(), i.rotations.stats},   {i.updates.name(), i.updates.stats},
          {i.estimates.name(), i.estimates.stats},   {i.status.name(), i.status.stats},
          {i.coarse.name(), i.coarse.stats},
          {i.separators.name(), i.separators.stats}, {i.sightings.name(), i.sightings.stats},
          {i.landmarks.name(), i.landmarks.stats},
          {i.chunks.name(), i.chunks.stats},         {i.trajectories.name(), i.trajectories.stats},
          {i.chains.name(), i.chains.stats}};
}

std::uint64_t DdsTransport::samples_rejected() const { return impl_->rejections.total(); }

const std::map<std::string, std::uint64_t>& DdsTransport::caps_hit() const { return impl_->caps.hits(); }

std::map<std::string, std::uint64_t> DdsTransport::rejections_by_reason() const {
  auto reasons = impl_->rejections.by_reason();
  if (const auto n = impl_->participant_listener.unauthenticated()) reasons["dds/unauthenticated_participant"] = n;
  return reasons;
}

}  // namespace cmap::peers

#include "peers/peer/peer.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdint>
#include <filesystem>
#include <thread>

#include "common/clock.h"
#include "io/dataset.h"
#include "io/g2o_io.h"
#include "peers/peer/peer_fingerprint.h"

namespace cmap::peers {
namespace {

// A separator's identity: its directed pair of poses, as the topic keys it.
// Not regardless of direction: when two robots see each other at the same
// stamp, A's measurement A->B and B's B->A are two constraints, and a robot
// that kept only its own would optimise a different team graph than the
// other, so the team could never agree.
std::pair<Key, Key> Identity(const PoseConstraint& c) { return {c.from, c.to}; }

// The robot's share of the multi-robot folder, as ReadMultiRobotFolder
// splits it; the team is every robot with a file there.
StatusOr<PeerState> StateFromData(const PeerConfig& config) {
  if (config.g2o_folder.empty()) {
    return InvalidArgument("no data: set data.g2o_folder or pass --data");
  }
  G2oReadOptions options;
  options.information = config.information;
  auto team = ReadMultiRobotFolder(config.g2o_folder, options);
  if (!team.ok()) return team.status();
  PeerState state;
  for (auto& sub : team->robots) {
    state.team.insert(sub.robot);
    if (sub.robot == config.robot_id) state.problem = std::move(sub);
  }
  if (!state.team.count(config.robot_id)) {
    return NotFound(fmt::format("{} holds no file for robot {}", config.g2o_folder, config.robot_id));
  }
  return state;
}

// The robot's recording run through the front end; the team is every robot
// of the dataset.
// The whole recording, a vertex at a time so that a stop request is seen
// between vertices (steps build the graph one call builds:
// RobotFrontEnd.ProcessUntilInStepsBuildsTheGraphOneCallBuilds).
Status ProcessRecordingUnlessStopped(mapping::RobotFrontEnd* front_end, const std::atomic<bool>* stop) {
  if (stop == nullptr) return front_end->ProcessRecording();
  CMAP_RETURN_IF_ERROR(front_end->Plan());
  spdlog::info("front end: processing the recording ({} vertices)", front_end->VertexStamps().size());
  while (const auto next = front_end->NextVertexStamp()) {
    if (stop->load()) return Cancelled("stopped while the front end processed the recording");
    CMAP_RETURN_IF_ERROR(front_end->ProcessUntil(*next, {}));
  }
  return front_end->ProcessRecording();  // what is stamped after the last vertex
}

StatusOr<PeerState> StateFromRecording(const PeerConfig& config, const std::atomic<bool>* stop,
                                       std::unique_ptr<mapping::RobotFrontEnd>* front_end) {
  auto dataset = ReadDataset(config.dataset);
  if (!dataset.ok()) return dataset.status();
  PeerState state;
  for (const RobotDataset& r : dataset->robots) {
    state.team.insert(r.id);
    if (r.name == config.robot_name && r.id != config.robot_id) {
      return InvalidArgument(fmt::format("robot.id is {}, but {} gives '{}' id {}", config.robot_id,
                                         config.dataset, r.name, r.id));
    }
  }
  if (config.live.enabled) {  // the data is still to come (Peer::WaitForLiveData)
    auto created = mapping::RobotFrontEnd::CreateLive(*dataset, config.robot_name, config.front_end);
    if (!created.ok()) return created.status();
    state.problem = (*created)->subgraph();
    *front_end = std::move(*created);
    return state;
  }
  auto created = mapping::RobotFrontEnd::Create(*dataset, config.robot_name, config.front_end);
  if (!created.ok()) return created.status();
  const auto t0 = SteadySeconds();
  // Online: only what the robot knows at the start; Peer::StepPlayback plays the rest.
  const bool online = config.loop.playback_rate > 0.0;
  CMAP_RETURN_IF_ERROR(online ? (*created)->ProcessUntil(0.0, {})
                              : ProcessRecordingUnlessStopped(created->get(), stop));
  if (online) {
    state.played_until_s = 0.0;
  } else {
    const mapping::FrontEndStats& f = (*created)->stats();
    spdlog::info("front end: {} vertices, {} keyframes ({} scans rejected), {} loop closures ({} refused "
                 "by the odometry gate), {} sightings of other robots, in {:.1f} s ({:.1f} s CPU in "
                 "features, {:.1f} s in matching)",
                 f.vertices, f.keyframes, f.scans_rejected, f.loop_closures, f.loop_closures_gated,
                 f.sightings, SteadySeconds() - t0, f.features_cpu_s, f.matching_cpu_s);
  }
  state.problem = (*created)->subgraph();
  *front_end = std::move(*created);
  return state;
}

// A restarted online peer: the front end replayed to where the state says
// it had played (the same data gives the same vertices and edges, which the
// state already holds), so playback goes on from there. Past the end of the
// recording there is nothing to play, and the front end is dropped.
Status ResumePlayback(const PeerConfig& config, const PeerState& state,
                      std::unique_ptr<mapping::RobotFrontEnd>* front_end) {
  auto dataset = ReadDataset(config.dataset);
  if (!dataset.ok()) return dataset.status();
  auto created = mapping::RobotFrontEnd::Create(*dataset, config.robot_name, config.front_end);
  if (!created.ok()) return created.status();
  CMAP_RETURN_IF_ERROR((*created)->ProcessUntil(state.played_until_s, {}));
  if ((*created)->done()) return Status::Ok();
  spdlog::info("replayed the recording to {:.0f} s from the state ({} vertices); playing on",
               state.played_until_s, (*created)->subgraph().inner.num_poses());
  *front_end = std::move(*created);
  return Status::Ok();
}

}  // namespace

namespace {

// The recording's stamp of every vertex: the front end's, or for a peer
// restarted without one, the same choice of vertices made again (cheap: no
// scan is read). None for a team from g2o files.
StatusOr<std::map<Key, double>> VertexStamps(const PeerConfig& config, mapping::RobotFrontEnd* front_end) {
  if (front_end) return front_end->VertexStamps();
  if (config.dataset.empty()) return std::map<Key, double>();
  auto dataset = ReadDataset(config.dataset);
  if (!dataset.ok()) return dataset.status();
  auto planner = mapping::RobotFrontEnd::Create(*dataset, config.robot_name, config.front_end);
  if (!planner.ok()) return planner.status();
  CMAP_RETURN_IF_ERROR((*planner)->Plan());
  return (*planner)->VertexStamps();
}

// Incarnations order a robot's lives: peers drop whatever is older than the
// newest they have seen of it. A restart from the state counts on from the
// persisted one; a restart without it (a new --out, a wiped disk, replaced
// hardware) must still come out newer, so every life starts at least at the
// wall clock's seconds since 2026-01-01, which a later start cannot undercut
// unless the clock goes back.
std::uint32_t NextIncarnation(std::uint32_t persisted) {
  constexpr long long k2026 = 1767225600;  // 2026-01-01T00:00:00Z, Unix seconds
  const long long now = std::chrono::duration_cast<std::chrono::seconds>(
                            std::chrono::system_clock::now().time_since_epoch()).count();
  const long long clock = std::clamp(now - k2026, 0LL, static_cast<long long>(UINT32_MAX - 1));
  return std::max(persisted + 1, static_cast<std::uint32_t>(clock));
}

}  // namespace

StatusOr<std::unique_ptr<Peer>> Peer::Create(const PeerConfig& config, const std::atomic<bool>* stop) {
  if (config.output_dir.empty()) return InvalidArgument("no output directory: set output.dir or pass --out");
  if (config.live.enabled && config.dataset.empty()) {
    return InvalidArgument("live needs a dataset (data.dataset or --data): its dataset.yaml and calib.yaml describe "
                           "the team and the sensors");
  }
  std::error_code ec;
  std::filesystem::create_directories(config.output_dir, ec);
  if (ec) return IoError(fmt::format("cannot create {}: {}", config.output_dir, ec.message()));
  const PeerPaths paths = MakePeerPaths(config.output_dir);
  int stale = 0;
  for (const std::string& file : {paths.state_json, paths.status_json, paths.estimate_tum, paths.estimate_g2o,
                                  paths.vertex_stamps_csv}) {
    stale += RemoveStaleTemporaries(file);
  }
  if (stale > 0) spdlog::warn("removed {} temporary file(s) a crashed earlier run left in {}", stale, config.output_dir);
  auto source = DataFingerprint(config);
  if (!source.ok()) return source.status();
  auto persisted = config.fresh ? StatusOr<PeerState>(NotFound("--fresh")) : LoadPeerState(paths.state_json);
  const bool recovered = persisted.ok();
  if (!recovered && persisted.status().code() != StatusCode::kNotFound) return persisted.status();
  if (recovered && persisted->source != *source) {
    return FailedPrecondition(fmt::format(
        "{} was built from other data ({}; this run's is {}): start with --fresh to discard it", paths.state_json,
        persisted->source.empty() ? "not recorded" : persisted->source, *source));
  }
  if (recovered && persisted->problem.robot != config.robot_id) {
    return InvalidArgument(fmt::format("{} belongs to robot {}, not {}", paths.state_json,
                                       persisted->problem.robot, config.robot_id));
  }
  std::unique_ptr<mapping::RobotFrontEnd> front_end;
  auto state = recovered              ? std::move(persisted)
               : config.dataset.empty() ? StateFromData(config)
                                        : StateFromRecording(config, stop, &front_end);
  if (!state.ok()) return state.status();
  if (recovered && !config.dataset.empty() && config.loop.playback_rate > 0.0 && state->played_until_s >= 0.0) {
    CMAP_RETURN_IF_ERROR(ResumePlayback(config, *state, &front_end));
  }
  state->incarnation = NextIncarnation(state->incarnation);
  state->source = *source;
  PeerOutlierOptions outlier_options = config.outliers;
  if (config.dataset.empty() && !outlier_options.pcm_data) outlier_options.pcm_enabled = false;  // a g2o team's own
  auto outliers = PeerOutliers::Create(config.robot_id, outlier_options);
  if (!outliers.ok()) return outliers.status();
  std::unique_ptr<Peer> peer(new Peer(config, std::move(*state), recovered));
  peer->outliers_ = std::move(*outliers);
  auto stamps = VertexStamps(config, front_end.get());
  if (!stamps.ok()) return stamps.status();
  peer->vertex_stamps_ = std::move(*stamps);
  if (front_end) {
    peer->front_end_ = std::move(front_end);
    peer->team_matching_ = config.front_end.team_matching ? TeamMatching::kWaitingForRound : TeamMatching::kOff;
  }
  if (config.live.enabled) CMAP_RETURN_IF_ERROR(peer->CreateLiveInput());
  if (config.map.enabled && !config.dataset.empty()) {
    auto map = PeerMap::Create(config.map, config.robot_id, config.dataset,
                               config.front_end.keyframe_period_s,
                               (std::filesystem::path(config.output_dir) / "map").string(), config.live.enabled);
    if (!map.ok()) return map.status();
    peer->map_ = std::move(*map);
  }
  CMAP_RETURN_IF_ERROR(peer->Persist());
  auto transport = DdsTransport::Create(config.robot_id, peer->state_.team, config.dds);
  if (!transport.ok()) return transport.status();
  peer->transport_ = std::move(*transport);
  if (!config.dds.keystore.empty()) {
    spdlog::info("DDS Security on: robot {}'s enclave of keystore {}", config.robot_id, config.dds.keystore);
  }
  if (config.ros2.enabled) {
    auto ros2 = PeerRos2Output::Create(config);
    if (!ros2.ok()) return ros2.status();
    peer->ros2_ = std::move(*ros2);
    if (peer->map_ && config.ros2.map) peer->map_->RequestSnapshot();
  }
  return peer;
}

Peer::Peer(PeerConfig config, PeerState state, bool recovered)
    : config_(std::move(config)),
      paths_(MakePeerPaths(config_.output_dir)),
      state_(std::move(state)),
      recovered_(recovered),
      start_time_(SteadySeconds()) {}

Peer::~Peer() = default;

double Peer::Now() const { return SteadySeconds() - start_time_; }

// Publishes the separators this robot brought, waits for its neighbours,
// and creates the agent.
Status Peer::Start(const std::atomic<bool>& stop) {
  if (live_input_) CMAP_RETURN_IF_ERROR(WaitForLiveData(stop));
  RobotSubgraph& problem = state_.problem;
  std::set<RobotId> neighbours;
  for (const PoseConstraint& c : problem.separators) {
    const RobotId a = KeyRobot(c.from).value_or(-1), b = KeyRobot(c.to).value_or(-1);
    neighbours.insert(a == problem.robot ? b : a);
    const SeparatorProvenance p = ProvenanceOf(state_, c);
    if (p.publisher == problem.robot) transport_->PublishSeparator({c, problem.robot, p.origin, 1.0f});
  }
  if (front_end_) {
    for (const mapping::Sighting& s : front_end_->sightings()) neighbours.insert(s.target);
  }
  spdlog::info("robot {} incarnation {} ({}): {} poses, {} separators to robots [{}]",
               problem.robot, state_.incarnation, recovered_ ? "recovered from state" : "from data",
               problem.inner.num_poses(), problem.separators.size(), fmt::join(neighbours, ", "));
  // A recovered graph was tested when it was made.
  if (!recovered_) problem.inner = outliers_->FilterLoopClosures(problem.inner);
  for (const PoseConstraint& c : problem.separators) (void)outliers_->AddCandidate(DdsTransport::AsReceived(c));
  problem.separators.clear();
  PublishChain();
  while (!stop && Now() < config_.loop.startup_wait_s) {
    TakeChains();
    TakeSummaries();  // what arrives meanwhile is taken (and capped) as it will be later
    StepMap();
    const auto live = transport_->LiveRobots();
    if (std::includes(live.begin(), live.end(), neighbours.begin(), neighbours.end()) &&
        outliers_->num_waiting() == 0) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  TakeChains();
  for (const PoseConstraint& c : outliers_->Update().admit) problem.separators.push_back(c);
  spdlog::info("live robots after {:.2f} s: [{}]; {} separators kept, {} waiting for a neighbour's odometry chain",
               Now(), fmt::join(transport_->LiveRobots(), ", "), problem.separators.size(), outliers_->num_waiting());
  PublishSightings();
  auto agent = consensus::Agent::Create(state_.problem, config_.consensus, transport_.get(),
                                        state_.incarnation);
  if (!agent.ok()) return agent.status();
  agent_ = std::move(*agent);
  if (front_end_) {  // the agent holds the front end's graph so far
    handed_constraints_ = front_end_->subgraph().inner.constraints().size();
    handed_priors_ = front_end_->subgraph().inner.attitude_priors().size();
  }
  TakeSightings();
  live_ = transport_->LiveRobots();
  if (map_) map_->AddOwnKeyframes(OwnStamps(agent_->problem().inner.poses()));
  // Recording time goes on from where a restarted peer had played to.
  const double played = std::max(0.0, state_.played_until_s);
  const double rate = config_.loop.playback_rate;
  playback_start_s_ = Now() - (rate > 0.0 ? played / rate : 0.0);
  next_epoch_s_ = played + config_.loop.online_epoch_s;
  return Status::Ok();
}

void Peer::TakeSeparators() {
  const PoseGraph& inner = agent_->problem().inner;
  std::vector<SeparatorSample> samples = transport_->TakeSeparators();
  // Separators to own vertices the playback has not reached yet, retried.
  samples.insert(samples.begin(), pending_separators_.begin(), pending_separators_.end());
  pending_separators_.clear();
  for (const SeparatorSample& s : samples) {
    const PoseConstraint& c = s.constraint;
    if (Playing() && inner.HasPose(c.from) == inner.HasPose(c.to) &&
        (KeyRobot(c.from) == config_.robot_id || KeyRobot(c.to) == config_.robot_id)) {
      pending_separators_.push_back(s);
      continue;
    }
    if (inner.HasPose(c.from) == inner.HasPose(c.to)) {
      // Between two other robots: not this robot's to take. Naming a vertex
      // of this robot it does not have: the sender keeps it, so say so.
      if (KeyRobot(c.from) == config_.robot_id || KeyRobot(c.to) == config_.robot_id) {
        RefuseSeparator(s, "unknown_own_vertex", "it names a vertex of this robot that its graph does not have");
      }
      continue;
    }
    auto added = outliers_->AddCandidate(c);  // as received: the wire form already
    if (!added.ok()) {
      RefuseSeparator(s, "refused", added.status().message());
      continue;
    }
    if (!*added) continue;
    spdlog::info("separator {}->{} ({}) from robot {}", KeyToString(c.from), KeyToString(c.to),
                 SeparatorOriginName(s.origin), s.publisher);
    state_.provenance.try_emplace(Identity(c), SeparatorProvenance{s.publisher, s.origin});
  }
}

void Peer::RefuseSeparator(const SeparatorSample& s, const std::string& reason, const std::string& why) {
  if (separators_refused_[reason]++ == 0 || spdlog::should_log(spdlog::level::debug)) {
    spdlog::warn("separator {}->{} from robot {} refused ({}; further ones are only counted): {}",
                 KeyToString(s.constraint.from), KeyToString(s.constraint.to), s.publisher, reason, why);
  }
}

void Peer::TakeChains() {
  for (const OdometryChainSample& chain : transport_->TakeOdometryChains()) outliers_->TakeChain(chain);
}

// Sent with PCM off too: a neighbour admits a separator to this robot only
// once its chain lists the vertex the separator names.
void Peer::PublishChain() {
  const PoseGraph& inner = agent_ ? agent_->problem().inner : state_.problem.inner;
  transport_->PublishOdometryChain(outliers_->OwnChain(inner, state_.incarnation));
}

// One of this robot's own separators (detections of it, team matches) to
// the consistency test, in the form its neighbours receive it.
void Peer::Offer(const PoseConstraint& separator, SeparatorOrigin origin) {
  state_.provenance.try_emplace(Identity(separator), SeparatorProvenance{config_.robot_id, origin});
  auto added = outliers_->AddCandidate(DdsTransport::AsReceived(separator));
  if (!added.ok()) {
    spdlog::warn("own separator {}->{} refused: {}", KeyToString(separator.from), KeyToString(separator.to),
                 added.status().message());
  }
}

// The agent takes out what the test no longer keeps and adds what it keeps
// anew; a separator the agent holds already (the same directed vertex pair)
// is not added twice.
void Peer::ApplyOutlierDecision() {
  const auto decision = outliers_->Update();
  if (decision.admit.empty() && decision.withdraw.empty()) return;
  for (const PoseConstraint& c : decision.withdraw) {
    if (Status st = agent_->RemoveSeparator(c.from, c.to); st.ok()) {
      spdlog::info("withdrew separator {}->{}: no longer pairwise consistent", KeyToString(c.from), KeyToString(c.to));
    }
  }
  std::set<std::pair<Key, Key>> known;
  for (const auto& c : agent_->problem().separators) known.insert(Identity(c));
  for (const PoseConstraint& c : decision.admit) {
    if (!known.insert(Identity(c)).second) continue;
    if (Status st = agent_->AddSeparator(c); !st.ok()) {
      spdlog::warn("separator {}->{} not added: {}", KeyToString(c.from), KeyToString(c.to), st.message());
      continue;
    }
    spdlog::info("added separator {}->{}", KeyToString(c.from), KeyToString(c.to));
  }
  dirty_ = true;
  last_persist_s_ = -1e9;  // a changed constraint set is persisted at once
}

// Own detections, composed by the front end, to their targets.
void Peer::PublishSightings() {
  if (!front_end_) return;
  const std::vector<mapping::Sighting>& all = front_end_->sightings();
  for (; published_sightings_ < all.size(); ++published_sightings_) transport_->PublishSighting(all[published_sightings_]);
}

// Other robots' sightings of this one completed into separators (added and
// published: the observer learns them from the separator topic). One near
// vertices not played yet waits; a refused one is counted by the front end.
void Peer::TakeSightings() {
  std::vector<mapping::Sighting> sightings = transport_->TakeSightings();
  if (!front_end_) return;  // a g2o team has no odometry to compose
  sightings.insert(sightings.begin(), pending_sightings_.begin(), pending_sightings_.end());
  pending_sightings_.clear();
  std::set<std::pair<Key, Key>> known;  // in this batch
  for (const mapping::Sighting& s : sightings) {
    auto c = front_end_->ResolveSighting(s);
    if (!c.ok()) {
      if (c.status().code() == StatusCode::kFailedPrecondition) {
        pending_sightings_.push_back(s);
      } else {
        spdlog::warn("{}", c.status().message());
      }
      continue;
    }
    if (!known.insert(Identity(*c)).second) continue;
    transport_->PublishSeparator({*c, config_.robot_id, SeparatorOrigin::kDetection, 1.0f});
    Offer(*c, SeparatorOrigin::kDetection);
  }
}

// The stamps of those of `poses` that are own vertices with a stamp.
std::map<Key, double> Peer::OwnStamps(const std::map<Key, Pose3>& poses) const {
  std::map<Key, double> out;
  for (const auto& [key, pose] : poses) {
    if (const auto it = vertex_stamps_.find(key); it != vertex_stamps_.end()) out.insert(*it);
  }
  return out;
}

// Neighbours' summaries into the front end's store (drained without one, so
// they are counted and freed, not held by DDS).
void Peer::TakeSummaries() {
  if (!front_end_) {
    transport_->TakeLandmarks();
    return;
  }
  const double now = Now();
  for (const matching::LandmarkSummary& summary : transport_->TakeLandmarks()) {
    if (Status st = front_end_->AddSummary(summary); !st.ok()) {
      spdlog::warn("landmark summary of robot {} keyframe {} dropped: {}", summary.robot_id,
                   summary.keyframe_id, st.message());
      continue;
    }
    summary_senders_.insert(static_cast<RobotId>(summary.robot_id));
    last_summary_s_ = now;
    if (config_.false_team_matches > 0) {
      others_keyframes_.push_back({MakeKey(static_cast<RobotId>(summary.robot_id), summary.keyframe_id),
                                   summary.T_enu_keyframe});
    }
  }
}

void Peer::StepTeamMatching() {
  TakeSummaries();
  if (!front_end_) return;
  const double now = Now();
  switch (team_matching_) {
    case TeamMatching::kOff:
    case TeamMatching::kDone:
      return;
    case TeamMatching::kWaitingForRound: {
      if (!agent_->done() || Playing()) return;
      // Matched at this estimate too, not at whatever round runs when the
      // others' summaries are in: theirs were placed at the end of their
      // first round, as these are, so both sides share a frame and the
      // matches do not depend on when rounds fall.
      matching_estimate_ = agent_->estimate();
      const auto summaries = front_end_->Summaries(matching_estimate_);
      for (const auto& summary : summaries) {
        transport_->PublishLandmarks(summary);
        if (config_.false_team_matches > 0) {
          own_keyframes_.push_back({MakeKey(config_.robot_id, summary.keyframe_id), summary.T_enu_keyframe});
        }
      }
      summaries_published_s_ = now;
      team_matching_ = TeamMatching::kCollecting;
      spdlog::info("published {} landmark summaries ({} kB of keypoints and descriptors) at the round-{} estimate",
                   summaries.size(), front_end_->stats().summary_bytes / 1000, agent_->summary().round);
      return;
    }
    case TeamMatching::kCollecting: {
      bool everyone = true;
      for (RobotId r : transport_->LiveRobots()) everyone &= r == config_.robot_id || summary_senders_.count(r) > 0;
      const double quiet = now - std::max(summaries_published_s_, last_summary_s_);
      const double waited = now - summaries_published_s_;
      if (quiet < config_.loop.team_matching_quiet_s) return;
      if (!everyone && waited < config_.loop.team_matching_timeout_s) return;
      next_keyframe_ = 0;
      team_matching_ = TeamMatching::kMatching;
      spdlog::info("matching {} keyframes against the {} landmarks held, with summaries from robots [{}]",
                   front_end_->num_keyframes(), front_end_->num_landmarks(), fmt::join(summary_senders_, ", "));
      return;
    }
    case TeamMatching::kMatching:
      if (next_keyframe_ < front_end_->num_keyframes()) {
        if (auto c = front_end_->MatchAgainstTeam(next_keyframe_++, matching_estimate_)) matched_.push_back(*c);
        return;
      }
      AddFalseTeamMatches();
      for (const PoseConstraint& c : matched_) {
        transport_->PublishSeparator({c, config_.robot_id, SeparatorOrigin::kMatching, 1.0f});
        Offer(c, SeparatorOrigin::kMatching);
      }
      spdlog::info("team matching: {} separators ({} more refused by the gate against the team estimate)",
                   matched_.size(), front_end_->stats().team_matches_gated);
      dirty_ = true;
      last_persist_s_ = -1e9;
      team_matching_ = TeamMatching::kDone;
      return;
  }
}

// Fault injection on request (false_team_matches.h), with the information of
// the robot's true matches, published and tested like them.
void Peer::AddFalseTeamMatches() {
  if (config_.false_team_matches <= 0) return;
  Matrix6d information = TypicalMatchInformation();
  if (!matched_.empty()) {
    information.setZero();
    for (const PoseConstraint& c : matched_) information += c.information / static_cast<double>(matched_.size());
  }
  const std::uint64_t seed = 0x5eedfa15eULL + static_cast<std::uint64_t>(config_.robot_id);
  const auto false_matches =
      DrawFalseTeamMatches(config_.false_team_matches, seed, own_keyframes_, others_keyframes_, information);
  false_team_matches_injected_ = static_cast<int>(false_matches.size());
  matched_.insert(matched_.end(), false_matches.begin(), false_matches.end());
  spdlog::warn("fault injection: {} false team matches added (of {} asked for)", false_matches.size(),
               config_.false_team_matches);
}

// Hands chunks and trajectories between the transport and the map; the
// map's worker does the work.
void Peer::StepMap() {
  std::vector<MapTrajectory> trajectories = transport_->TakeMapTrajectories();
  if (ros2_) {
    for (const MapTrajectory& t : trajectories) ros2_->AddTeamTrajectory(t);
  }
  if (!map_) {  // drained, so they are counted, not held
    transport_->TakeMapChunks();
    return;
  }
  for (const map::MapChunk& c : map_->TakeBuiltChunks()) transport_->PublishMapChunk(c);
  for (map::MapChunk& c : transport_->TakeMapChunks()) map_->AddChunk(std::move(c));
  for (MapTrajectory& t : trajectories) {
    if (t.robot != config_.robot_id) map_->AddTrajectory(std::move(t));
  }
}

// With ros2.map: the team map's clouds after each write that made a snapshot.
void Peer::PublishMapToRos2() {
  if (!map_ || !config_.ros2.map) return;
  std::optional<MapSnapshot> snapshot = map_->TakeSnapshot();
  if (!snapshot) return;
  map_->RequestSnapshot();  // for the next write
  if (Status st = ros2_->PublishMap(*snapshot, vertex_stamps_.empty() ? Now() : std::prev(vertex_stamps_.end())->second);
      !st.ok()) {
    spdlog::warn("ROS 2 map clouds: {}", st.message());
  }
}

// After a finished round: the own keyframes' estimates, for everyone's map
// (and this peer's), and the files written with them.
void Peer::PublishTrajectory() {
  if (!map_) return;
  MapTrajectory t;
  t.robot = config_.robot_id;
  t.incarnation = state_.incarnation;
  t.round = agent_->summary().round;
  t.publication = ++trajectory_publication_;
  t.num_separators = static_cast<std::uint32_t>(agent_->problem().separators.size());
  const PoseGraph& inner = agent_->problem().inner;
  for (const auto& [key, pose] : agent_->estimate()) {
    if (KeyRobot(key) == config_.robot_id && inner.HasPose(key)) t.T_team_keyframe.emplace(key, pose);
  }
  for (const auto& [key, pose] : t.T_team_keyframe) {  // the wire sends them only when every key has one
    if (const auto stamp = vertex_stamps_.find(key); stamp != vertex_stamps_.end()) t.stamp_s.emplace(key, stamp->second);
  }
  transport_->PublishMapTrajectory(t);
  map_->AddTrajectory(std::move(t));
  map_->RequestWrite();
}

void Peer::WatchMembership() {
  std::vector<RobotId> live = transport_->LiveRobots();
  const std::uint32_t round = agent_->summary().round;
  for (RobotId r : live_) {
    if (!std::binary_search(live.begin(), live.end(), r)) departed_.insert(r);
  }
  for (RobotId r : live) {
    // A robot seen for the first time is the agent's business (it starts a
    // round for a robot its schedule lacks); one that comes back is not.
    if (departed_.erase(r) > 0) {
      spdlog::info("robot {} is back (live robots [{}])", r, fmt::join(live, ", "));
      join_pending_ = true;
      join_round_ = round;
    }
  }
  live_ = std::move(live);
  if (!join_pending_) return;
  if (round > join_round_) {
    join_pending_ = false;  // a round begun after the return includes it
  } else if (agent_->done()) {
    join_pending_ = false;
    agent_->StartRound();
  }
}

// A gap in the loop longer than the participant lease in which the process
// used almost no CPU means it was stopped (a long solve uses CPU, and DDS's
// own threads keep the participant alive through it). The others may have
// dropped its participant while it, frozen, dropped nobody; Fast DDS then
// never re-matches the endpoints (DdsTransport::Rejoin), so rejoin afresh.
Status Peer::RejoinAfterStop() {
  const double wall = SteadySeconds(), cpu = ProcessCpuSeconds();
  const bool first = last_loop_s_ < 0.0;
  const double gap = wall - last_loop_s_, used = cpu - last_loop_cpu_s_;
  last_loop_s_ = wall;
  last_loop_cpu_s_ = cpu;
  if (first || gap <= config_.dds.participant_lease_s || used >= 0.25 * gap) return Status::Ok();
  spdlog::warn("the process was stopped for {:.1f} s (longer than the {:.1f} s participant lease): "
               "rejoining the domain with a new participant", gap, config_.dds.participant_lease_s);
  CMAP_RETURN_IF_ERROR(transport_->Rejoin());
  last_loop_s_ = SteadySeconds();  // the rejoin's own time is not a stop
  last_loop_cpu_s_ = ProcessCpuSeconds();
  return Status::Ok();
}

Status Peer::Persist() {
  if (agent_) {
    state_.problem = agent_->problem();
    for (const auto& [key, pose] : agent_->estimate()) {
      if (state_.problem.inner.HasPose(key)) CMAP_RETURN_IF_ERROR(state_.problem.inner.SetPose(key, pose));
    }
  }
  dirty_ = false;
  return SavePeerState(paths_.state_json, state_);
}

Status Peer::WriteOutputs(bool estimate) {
  if (estimate) {
    CMAP_RETURN_IF_ERROR(WriteEstimate(paths_, agent_->problem(), agent_->estimate(), vertex_stamps_));
  }
  PeerStatusReport r;
  r.robot = config_.robot_id;
  r.name = config_.robot_name;
  r.pid = static_cast<long>(::getpid());
  r.incarnation = state_.incarnation;
  r.recovered = recovered_;
  r.elapsed_s = Now();
  r.round_started_s = round_started_s_;
  r.done_s = done_s_;
  r.live_robots = transport_->LiveRobots();
  r.poses = agent_->problem().inner.num_poses();
  r.separators = static_cast<int>(agent_->problem().separators.size());
  r.received_separators = NumReceivedSeparators(state_);
  r.summary = agent_->summary();
  r.held_poses = agent_->HeldPoses();
  r.topics = transport_->stats();
  r.samples_rejected = transport_->samples_rejected();
  r.rejections_by_reason = transport_->rejections_by_reason();
  r.caps_hit = transport_->caps_hit();
  for (const auto& [reason, count] : separators_refused_) r.rejections_by_reason["cmap/separators/" + reason] += count;
  r.pcm_enabled = outliers_->pcm_enabled();
  r.pcm_pairs = outliers_->pairs();
  r.loop_closures = outliers_->loop_closures();
  r.pcm_waiting = outliers_->num_waiting();
  r.chains_refused = outliers_->chains_refused();
  r.false_team_matches_injected = false_team_matches_injected_;
  if (map_) r.map = map_->stats();
  if (live_input_) r.live = live_input_->stats();
  if (front_end_) {
    static constexpr const char* kPhase[] = {"off", "waiting_for_round", "collecting_summaries", "matching", "done"};
    r.front_end = front_end_->stats();
    r.keyframe_period_s = config_.front_end.keyframe_period_s;
    r.front_end_phase = kPhase[static_cast<int>(team_matching_)];
    r.busy = (team_matching_ != TeamMatching::kOff && team_matching_ != TeamMatching::kDone) || Playing();
  }
  // Own chunks still to build and publish: the map is not the team's yet.
  if (r.map) r.busy = r.busy || r.map->building();
  return WriteStatusJson(paths_.status_json, r);
}

Status Peer::Run(const std::atomic<bool>& stop) {
  CMAP_RETURN_IF_ERROR(Start(stop));
  CMAP_RETURN_IF_ERROR(WriteOutputs(true));
  while (!stop) {
    CMAP_RETURN_IF_ERROR(RejoinAfterStop());
    TakeSeparators();
    TakeSightings();
    TakeChains();
    ApplyOutlierDecision();
    WatchMembership();
    FeedLiveInput();
    StepPlayback();
    StepTeamMatching();
    StepMap();
    const bool worked = agent_->Step(Now());
    dirty_ |= worked;
    const double now = Now();
    if (agent_->summary().round != round_) {
      round_ = agent_->summary().round;
      round_started_s_ = now;
      done_s_ = -1.0;
    }
    const bool finished = agent_->done() && done_s_ < 0.0;
    if (finished) {
      done_s_ = now;
      settled_estimate_ = agent_->estimate();
      const auto& s = agent_->summary();
      spdlog::info("round {} {} after {:.3f} s: sweeps {}/{}/{}, local cost {:.6g}", s.round,
                   consensus::TerminationName(s.termination), now - round_started_s_,
                   s.sweeps_rotation, s.sweeps_pose, s.sweeps_refine, s.local_cost);
      PublishTrajectory();
    }
    if (finished || (dirty_ && now - last_persist_s_ >= config_.loop.persist_interval_s)) {
      CMAP_RETURN_IF_ERROR(Persist());
      CMAP_RETURN_IF_ERROR(WriteOutputs(true));
      last_persist_s_ = last_status_s_ = now;
    } else if (now - last_status_s_ >= config_.loop.status_interval_s) {
      CMAP_RETURN_IF_ERROR(WriteOutputs(false));
      last_status_s_ = now;
    }
    if (ros2_) {
      CMAP_RETURN_IF_ERROR(ros2_->MaybePublish(now, agent_->problem(), agent_->estimate(), vertex_stamps_));
      PublishMapToRos2();
    }
    if (!worked) std::this_thread::sleep_for(std::chrono::duration<double>(config_.loop.idle_sleep_s));
  }
  spdlog::info("stopping: round {} {}", agent_->summary().round,
               consensus::TerminationName(agent_->summary().termination));
  CMAP_RETURN_IF_ERROR(Persist());
  // The estimate and status first: a slow map write must not cost them.
  CMAP_RETURN_IF_ERROR(WriteOutputs(true));
  if (!map_) return Status::Ok();
  StepMap();  // what arrived last
  if (Status st = map_->Finish(); !st.ok()) spdlog::error("team map: {}", st.message());
  if (ros2_) PublishMapToRos2();  // the final map, for a late rviz2 (transient local)
  return WriteOutputs(false);
}

}  // namespace cmap::peers

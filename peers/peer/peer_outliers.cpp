#include "peers/peer/peer_outliers.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>

#include "peers/dds/dds_transport.h"

namespace cmap::peers {

bool PeerOutlierOptions::IsValid(std::string* why) const {
  if (!(pcm_probability > 0.0 && pcm_probability < 1.0)) {
    if (why) *why = fmt::format("outliers.pcm.probability {} must be in (0, 1)", pcm_probability);
    return false;
  }
  return true;
}

StatusOr<PeerOutliers> PeerOutliers::Create(RobotId self, const PeerOutlierOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument(why);
  outliers::PcmOptions pcm;
  pcm.probability = options.pcm_probability;
  auto filter = outliers::SeparatorFilter::Create(self, pcm);
  if (!filter.ok()) return filter.status();
  return PeerOutliers(self, options, std::move(*filter));
}

namespace {

bool Holds(const PoseGraph& graph, const PoseConstraint& c) {
  return std::any_of(graph.constraints().begin(), graph.constraints().end(),
                     [&](const PoseConstraint& h) { return outliers::SameMeasurement(h, c); });
}

}  // namespace

std::optional<outliers::PcmResult> PeerOutliers::TestLoopClosures(const PoseGraph& inner, const PoseGraph* held) {
  if (!options_.pcm_enabled || !options_.pcm_loop_closures) return std::nullopt;
  outliers::PcmOptions pcm;
  pcm.probability = options_.pcm_probability;
  auto result = outliers::LoopClosureConsistency(self_, inner, pcm);
  if (!result.ok()) {
    spdlog::warn("loop closures not tested for consistency: {}", result.status().message());
    return std::nullopt;
  }
  loop_closures_.tested = static_cast<int>(result->verdicts.size());
  loop_closures_.kept = result->kept;
  loop_closures_.rejected.clear();
  loop_closures_.rejected_after_admission = 0;
  for (const auto* v : result->Rejected()) {
    loop_closures_.rejected.push_back(*v);
    if (held == nullptr || !Holds(*held, v->measurement)) continue;
    ++loop_closures_.rejected_after_admission;
    const std::pair<Key, Key> keys{v->measurement.from, v->measurement.to};
    if (warned_after_admission_.insert(keys).second) {
      spdlog::warn("loop closure {}->{}, in the graph since an earlier epoch, is outside the consistent set now; "
                   "it stays", KeyToString(keys.first), KeyToString(keys.second));
    }
  }
  if (loop_closures_.tested > 0) {
    spdlog::info("loop closures: {} of {} kept by PCM ({} inconsistent, {} invalid)", result->kept,
                 loop_closures_.tested, result->inconsistent, result->invalid);
  }
  return std::move(*result);
}

PoseGraph PeerOutliers::FilterLoopClosures(const PoseGraph& inner) {
  const auto result = TestLoopClosures(inner, nullptr);
  return result ? outliers::WithoutRejected(inner, *result) : inner;
}

std::vector<PoseConstraint> PeerOutliers::FilterNewLoopClosures(const PoseGraph& inner, const PoseGraph& held,
                                                                std::vector<PoseConstraint> added) {
  const bool any = std::any_of(added.begin(), added.end(),
                               [](const PoseConstraint& c) { return c.kind == ConstraintKind::kLoopClosure; });
  const auto result = any ? TestLoopClosures(inner, &held) : std::nullopt;
  if (!result) return added;
  // The new set may readmit one refused in an earlier epoch: every kept
  // loop closure the agent lacks goes in, new or not.
  std::erase_if(added, [](const PoseConstraint& c) { return c.kind == ConstraintKind::kLoopClosure; });
  for (const PoseConstraint& c : inner.constraints()) {
    if (c.kind == ConstraintKind::kLoopClosure && !outliers::IsRejected(*result, c) && !Holds(held, c))
      added.push_back(c);
  }
  return added;
}

OdometryChainSample PeerOutliers::OwnChain(const PoseGraph& inner, std::uint32_t incarnation) {
  OdometryChainSample sample;
  sample.chain = DdsTransport::AsReceived(outliers::ExtractChain(self_, inner));
  sample.incarnation = incarnation;
  sample.publication = ++publication_;
  if (Status st = filter_.SetChain(sample.chain); !st.ok()) {
    spdlog::error("own odometry chain refused by the consistency test: {}", st.message());
  }
  return sample;
}

void PeerOutliers::TakeChain(const OdometryChainSample& sample) {
  const RobotId robot = sample.chain.robot;
  if (robot == self_) return;
  if (const auto it = newest_.find(robot); it != newest_.end() && !sample.NewerThan(it->second)) return;
  if (Status st = filter_.SetChain(sample.chain); !st.ok()) {
    ++chains_refused_;
    spdlog::warn("odometry chain of robot {} refused: {}", robot, st.message());
    return;
  }
  newest_.insert_or_assign(robot, sample);
}

StatusOr<bool> PeerOutliers::AddCandidate(const PoseConstraint& separator) {
  auto added = filter_.AddCandidate(separator);
  if (added.ok() && *added && !options_.pcm_enabled) unconfirmed_.push_back(separator);
  return added;
}

bool PeerOutliers::InNeighbourChain(Key key) const {
  const auto robot = KeyRobot(key);
  if (!robot) return false;
  const auto it = newest_.find(*robot);
  if (it == newest_.end()) return false;
  const std::vector<Key>& keys = it->second.chain.keys;  // increasing: BuildChain checked
  return std::binary_search(keys.begin(), keys.end(), key);
}

Key PeerOutliers::FarVertex(const PoseConstraint& separator) const {
  return KeyRobot(separator.from) == self_ ? separator.to : separator.from;
}

// Counted on the chains held now, not at the last Update: the start-up wait
// asks before the first Update.
int PeerOutliers::num_waiting() const {
  if (options_.pcm_enabled) return filter_.num_waiting();
  return static_cast<int>(std::count_if(unconfirmed_.begin(), unconfirmed_.end(),
                                        [this](const PoseConstraint& c) { return !InNeighbourChain(FarVertex(c)); }));
}

outliers::SeparatorFilter::Decision PeerOutliers::Update() {
  if (options_.pcm_enabled) return filter_.Update();
  outliers::SeparatorFilter::Decision decision;
  std::vector<PoseConstraint> still;
  for (PoseConstraint& c : unconfirmed_) {
    const Key far = FarVertex(c);
    if (InNeighbourChain(far)) {
      decision.admit.push_back(std::move(c));
      continue;
    }
    // A chain that has arrived without the vertex: a late chain is normal,
    // a vertex its robot never had is not; said once per robot.
    const RobotId other = *KeyRobot(far);
    if (newest_.count(other) && warned_missing_.insert(other).second) {
      spdlog::warn("separator {}->{} waits: robot {}'s odometry chain does not list {} (further ones are only "
                   "counted, as waiting_for_chains)", KeyToString(c.from), KeyToString(c.to), other, KeyToString(far));
    }
    still.push_back(std::move(c));
  }
  unconfirmed_ = std::move(still);
  return decision;
}

}  // namespace cmap::peers

#include "outliers/separator_filter.h"

#include <fmt/format.h>

#include <algorithm>
#include <tuple>
#include <vector>

#include "graph/information.h"

namespace cmap::outliers {
namespace {

// The same measurement twice (a sample received again) is SameMeasurement
// (pcm.h): bit for bit. Measurements that differ otherwise but run between
// the same vertices in the same direction (both robots' copies of a g2o
// folder's separator, rounded differently) are one measurement for PCM:
// Representative picks one.

// A measurement's pose oriented from the lower robot to the higher, then
// its information, as a sequence to order by: the same on both robots.
std::vector<double> OrientedOrder(const PoseConstraint& c) {
  const bool forward = KeyRobot(c.from).value_or(0) < KeyRobot(c.to).value_or(0);
  const Pose3 T = forward ? c.T_from_to : c.T_from_to.Inverse();
  std::vector<double> order = {T.translation.x(), T.translation.y(), T.translation.z(), T.rotation.x(),
                               T.rotation.y(),    T.rotation.z(),    T.rotation.w()};
  order.insert(order.end(), c.information.data(), c.information.data() + 36);
  return order;
}

const PoseConstraint& Representative(const std::vector<PoseConstraint>& measurements) {
  return *std::min_element(measurements.begin(), measurements.end(), [](const auto& a, const auto& b) {
    return OrientedOrder(a) < OrientedOrder(b);
  });
}

}  // namespace

TrajectoryChain ExtractChain(RobotId robot, const PoseGraph& inner) {
  TrajectoryChain chain;
  chain.robot = robot;
  for (const auto& [key, pose] : inner.poses()) {
    if (KeyRobot(key) == robot) chain.keys.push_back(key);
  }
  std::map<std::pair<Key, Key>, const PoseConstraint*> odometry;
  for (const auto& c : inner.constraints()) {
    if (c.kind == ConstraintKind::kOdometry) odometry.emplace(std::make_pair(c.from, c.to), &c);
  }
  for (std::size_t i = 1; i < chain.keys.size(); ++i) {
    const Key a = chain.keys[i - 1], b = chain.keys[i];
    auto it = odometry.find({a, b});
    if (it == odometry.end()) it = odometry.find({b, a});
    if (it == odometry.end()) continue;
    PoseConstraint step = *it->second;
    step.information = FromUpperTriangle(UpperTriangle(step.information));
    chain.steps.push_back(step);
  }
  return chain;
}

StatusOr<OdometryChain> BuildChain(const TrajectoryChain& chain) {
  PoseGraph graph;
  std::map<Key, std::size_t> index;
  for (Key key : chain.keys) {
    if (KeyRobot(key) != chain.robot) {
      return InvalidArgument(fmt::format("chain of robot {}: vertex {} is not its own", chain.robot, KeyToString(key)));
    }
    if (!index.empty() && key <= std::prev(index.end())->first) {
      return InvalidArgument(fmt::format("chain of robot {}: keys not increasing at {}", chain.robot, KeyToString(key)));
    }
    index.emplace(key, index.size());
    CMAP_RETURN_IF_ERROR(graph.AddPose(key, Pose3()));
  }
  for (PoseConstraint step : chain.steps) {
    const auto a = index.find(step.from), b = index.find(step.to);
    const std::string name = KeyToString(step.from) + "->" + KeyToString(step.to);
    if (a == index.end() || b == index.end() || std::max(a->second, b->second) != std::min(a->second, b->second) + 1) {
      return InvalidArgument(fmt::format("chain of robot {}: step {} does not join consecutive vertices",
                                         chain.robot, name));
    }
    if (Status st = ValidatePose(step.T_from_to); !st.ok()) {
      return InvalidArgument(fmt::format("chain of robot {}: step {}: {}", chain.robot, name, st.message()));
    }
    step.kind = ConstraintKind::kOdometry;
    if (Status st = graph.AddConstraint(step); !st.ok()) {
      return InvalidArgument(fmt::format("chain of robot {}: step {}: {}", chain.robot, name, st.message()));
    }
  }
  return OdometryChain::Build(graph, SegmentPoses::kOdometry);
}

StatusOr<SeparatorFilter> SeparatorFilter::Create(RobotId self, const PcmOptions& options) {
  CMAP_RETURN_IF_ERROR(options.Validate());
  return SeparatorFilter(self, options);
}

Status SeparatorFilter::SetChain(const TrajectoryChain& chain) {
  auto built = BuildChain(chain);
  if (!built.ok()) return built.status();
  chains_.insert_or_assign(chain.robot, std::move(*built));
  for (auto& [other, pair] : pairs_) {
    if (chain.robot == self_ || chain.robot == other) pair.dirty = true;
  }
  return Status::Ok();
}

StatusOr<bool> SeparatorFilter::AddCandidate(const PoseConstraint& separator) {
  const auto from = KeyRobot(separator.from), to = KeyRobot(separator.to);
  if (!from || !to || (*from == self_) == (*to == self_)) {
    return InvalidArgument(fmt::format("separator {}->{} does not join robot {} to another robot",
                                       KeyToString(separator.from), KeyToString(separator.to), self_));
  }
  const RobotId other = *from == self_ ? *to : *from;
  Pair& pair = pairs_[other];
  pair.state.self = self_;
  pair.state.other = other;
  auto& list = pair.by_vertices[{separator.from, separator.to}];
  for (const auto& held : list) {
    if (SameMeasurement(held, separator)) return false;
  }
  list.push_back(separator);
  pair.dirty = true;
  return true;
}

SeparatorFilter::Decision SeparatorFilter::Update() {
  Decision decision;
  for (auto& [other, pair] : pairs_) {
    pair.state.chain_known = chains_.count(other) > 0;
    if (!pair.dirty || !pair.state.chain_known || !chains_.count(self_)) continue;
    Run(other, &pair, &decision);
    pair.dirty = false;
  }
  return decision;
}

// PCM on one pair's representatives; the admitted set becomes the kept one.
void SeparatorFilter::Run(RobotId other, Pair* pair, Decision* decision) {
  std::vector<PoseConstraint> representatives;
  int duplicates = 0;
  for (const auto& [vertices, list] : pair->by_vertices) {
    representatives.push_back(Representative(list));
    duplicates += static_cast<int>(list.size()) - 1;
  }
  auto result = SeparatorConsistency(self_, chains_.at(self_), other, chains_.at(other), representatives, options_);
  if (!result.ok()) return;  // only invalid options, refused by Create
  std::map<std::pair<Key, Key>, PoseConstraint> kept;
  for (const PoseConstraint& c : result->Kept()) {
    kept.emplace(std::make_pair(c.from, c.to), c);
  }
  for (const auto& [vertices, c] : pair->admitted) {
    const auto it = kept.find(vertices);
    if (it == kept.end() || !SameMeasurement(it->second, c)) decision->withdraw.push_back(c);
  }
  for (const auto& [vertices, c] : kept) {
    const auto it = pair->admitted.find(vertices);
    if (it == pair->admitted.end() || !SameMeasurement(it->second, c)) decision->admit.push_back(c);
  }
  pair->admitted = std::move(kept);
  PairState& state = pair->state;
  state.candidates = static_cast<int>(representatives.size());
  state.duplicates = duplicates;
  state.kept = result->kept;
  state.rejected.clear();
  for (const MeasurementVerdict* v : result->Rejected()) state.rejected.push_back(*v);
  state.exact = result->exact;
  ++state.runs;
}

std::vector<PairState> SeparatorFilter::Pairs() const {
  std::vector<PairState> out;
  for (const auto& [other, pair] : pairs_) {
    PairState state = pair.state;
    state.chain_known = chains_.count(other) > 0;
    out.push_back(std::move(state));
  }
  return out;
}

int SeparatorFilter::num_waiting() const {
  int waiting = 0;
  for (const auto& [other, pair] : pairs_) {
    if (!chains_.count(other) || !chains_.count(self_)) waiting += static_cast<int>(pair.by_vertices.size());
  }
  return waiting;
}

}  // namespace cmap::outliers

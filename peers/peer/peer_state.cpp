#include "peers/peer/peer_state.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <type_traits>
#include <nlohmann/json.hpp>

#include "graph/information.h"
#include "io/trajectory_io.h"

namespace cmap::peers {
namespace {

using nlohmann::json;

// 2: every separator names its publisher and origin. 1: a count of
// received separators, the tail of the list.
constexpr int kFormatVersion = 2;

// An integer of type T held in `j`, or invalid_argument naming `what`: nlohmann's get<T>()
// converts a float with a static_cast (undefined beyond T's range) and wraps negative
// numbers into unsigned types, so both are refused here.
template <typename T>
T Integer(const json& j, const char* what) {
  static_assert(std::is_integral_v<T>);
  using Limits = std::numeric_limits<T>;
  bool fits = false;
  if (j.is_number_unsigned()) {
    fits = j.get<std::uint64_t>() <= std::uint64_t(Limits::max());
  } else if (j.is_number_integer()) {
    const std::int64_t v = j.get<std::int64_t>();
    fits = v >= 0 ? std::uint64_t(v) <= std::uint64_t(Limits::max()) : std::is_signed_v<T> && v >= std::int64_t(Limits::min());
  }
  if (!fits) {
    throw std::invalid_argument(
        fmt::format("{} must be an integer in [{}, {}], not {}", what, Limits::min(), Limits::max(), j.dump()));
  }
  return j.get<T>();
}

// A robot id in the range of graph keys (graph/key.h).
RobotId RobotIdFrom(const json& j, const char* what) {
  const auto id = Integer<RobotId>(j, what);
  if (id < 0 || id >= kMaxRobots) throw std::invalid_argument(fmt::format("{} {} is not in [0, {})", what, id, kMaxRobots));
  return id;
}

json PoseToJson(const Pose3& p) {
  const auto& q = p.rotation;
  return {p.translation.x(), p.translation.y(), p.translation.z(), q.x(), q.y(), q.z(), q.w()};
}

Pose3 PoseFromJson(const json& j) {
  const auto v = j.get<std::vector<double>>();
  if (v.size() != 7) throw std::invalid_argument("a pose needs 7 numbers");
  return Pose3(Eigen::Quaterniond(v[6], v[3], v[4], v[5]), Eigen::Vector3d(v[0], v[1], v[2]));
}

json ConstraintToJson(const PoseConstraint& c) {
  const Eigen::Matrix<double, 21, 1> upper = UpperTriangle(c.information);
  return {{"from", c.from},
          {"to", c.to},
          {"kind", static_cast<int>(c.kind)},
          {"T_from_to", PoseToJson(c.T_from_to)},
          {"information_upper", std::vector<double>(upper.data(), upper.data() + 21)}};
}

PoseConstraint ConstraintFromJson(const json& j) {
  PoseConstraint c;
  c.from = Integer<Key>(j.at("from"), "from");
  c.to = Integer<Key>(j.at("to"), "to");
  const int kind = Integer<int>(j.at("kind"), "kind");
  if (kind < 0 || kind > static_cast<int>(ConstraintKind::kAbsolute)) {
    throw std::invalid_argument(fmt::format("constraint kind {}", kind));
  }
  c.kind = static_cast<ConstraintKind>(kind);
  c.T_from_to = PoseFromJson(j.at("T_from_to"));
  const auto upper = j.at("information_upper").get<std::vector<double>>();
  if (upper.size() != 21) throw std::invalid_argument("information needs 21 numbers");
  c.information = FromUpperTriangle(Eigen::Map<const Eigen::Matrix<double, 21, 1>>(upper.data()));
  return c;
}

// Rebuilds the subgraph through PoseGraph's validating Add* calls, so a
// corrupted file cannot produce an invalid graph.
StatusOr<RobotSubgraph> SubgraphFromJson(const json& j) {
  RobotSubgraph sub;
  sub.robot = RobotIdFrom(j.at("robot"), "robot");
  for (const auto& p : j.at("poses")) {
    const Key key = Integer<Key>(p.at(0), "pose key");
    if (KeyRobot(key) != sub.robot) {
      return InvalidArgument(fmt::format("pose {} is not robot {}'s", KeyToString(key), sub.robot));
    }
    CMAP_RETURN_IF_ERROR(sub.inner.AddPose(key, PoseFromJson(p.at(1))));
  }
  for (const auto& c : j.at("inner")) CMAP_RETURN_IF_ERROR(sub.inner.AddConstraint(ConstraintFromJson(c)));
  for (const auto& k : j.at("fixed")) CMAP_RETURN_IF_ERROR(sub.inner.SetFixed(Integer<Key>(k, "fixed key")));
  for (const auto& a : j.value("attitude_priors", json::array())) {
    AttitudePrior prior;
    prior.pose = Integer<Key>(a.at(0), "attitude prior key");
    const auto up = a.at(1).get<std::vector<double>>();
    if (up.size() != 3) throw std::invalid_argument("attitude prior up vector needs 3 numbers");
    prior.up_in_pose = Eigen::Vector3d(up[0], up[1], up[2]);
    prior.information = a.at(2).get<double>();
    CMAP_RETURN_IF_ERROR(sub.inner.AddAttitudePrior(prior));
  }
  for (const auto& c : j.at("separators")) {
    PoseConstraint s = ConstraintFromJson(c);
    CMAP_RETURN_IF_ERROR(ValidatePose(s.T_from_to));
    CMAP_RETURN_IF_ERROR(CheckInformation(s.information));
    const Key far = sub.inner.HasPose(s.from) ? s.to : s.from;
    const std::optional<RobotId> far_robot = KeyRobot(far);
    if (sub.inner.HasPose(s.from) == sub.inner.HasPose(s.to) || !far_robot || *far_robot == sub.robot) {
      return InvalidArgument(fmt::format("separator {}->{} does not join one own vertex to "
                                         "another robot's", KeyToString(s.from), KeyToString(s.to)));
    }
    sub.separators.push_back(s);
  }
  return sub;
}

// Format 1: the last `received_separators` of the list came over DDS (from
// the robot at their other end), the rest are the robot's own.
Status LegacyProvenance(const json& j, PeerState* state) {
  const auto& separators = state->problem.separators;
  const int received = Integer<int>(j.at("received_separators"), "received_separators");
  if (received < 0 || std::size_t(received) > separators.size()) {
    return InvalidArgument(fmt::format("received_separators {} is not in [0, {}] (the separators it holds)", received,
                                       separators.size()));
  }
  for (std::size_t i = separators.size() - std::size_t(received); i < separators.size(); ++i) {
    const PoseConstraint& c = separators[i];
    const Key far = state->problem.inner.HasPose(c.from) ? c.to : c.from;
    state->provenance[{c.from, c.to}] = {*KeyRobot(far), SeparatorOrigin::kGiven};
  }
  return Status::Ok();
}

// Format 2: each separator's publisher (one of its two robots) and origin.
Status ProvenanceFromJson(const json& separators, PeerState* state) {
  const auto& held = state->problem.separators;
  for (std::size_t i = 0; i < held.size(); ++i) {
    const PoseConstraint& c = held[i];
    const RobotId publisher = RobotIdFrom(separators[i].at("publisher"), "separator publisher");
    const int origin = Integer<int>(separators[i].at("origin"), "separator origin");
    if (publisher != KeyRobot(c.from) && publisher != KeyRobot(c.to)) {
      return InvalidArgument(fmt::format("separator {}->{}: publisher {} is neither of its robots", KeyToString(c.from),
                                         KeyToString(c.to), publisher));
    }
    if (origin < 1 || origin > 3) {
      return InvalidArgument(fmt::format("separator {}->{}: origin {} is not 1, 2 or 3", KeyToString(c.from),
                                         KeyToString(c.to), origin));
    }
    state->provenance[{c.from, c.to}] = {publisher, static_cast<SeparatorOrigin>(origin)};
  }
  return Status::Ok();
}

}  // namespace

SeparatorProvenance ProvenanceOf(const PeerState& state, const PoseConstraint& separator) {
  const auto it = state.provenance.find({separator.from, separator.to});
  return it != state.provenance.end() ? it->second : SeparatorProvenance{state.problem.robot, SeparatorOrigin::kGiven};
}

int NumReceivedSeparators(const PeerState& state) {
  int received = 0;
  for (const auto& [pair, p] : state.provenance) received += p.publisher != state.problem.robot;
  return received;
}

Status SavePeerState(const std::string& path, const PeerState& state) {
  const RobotSubgraph& sub = state.problem;
  json poses = json::array(), inner = json::array(), separators = json::array();
  for (const auto& [key, pose] : sub.inner.poses()) poses.push_back({key, PoseToJson(pose)});
  for (const auto& c : sub.inner.constraints()) inner.push_back(ConstraintToJson(c));
  for (const auto& c : sub.separators) {
    json j = ConstraintToJson(c);
    const SeparatorProvenance p = ProvenanceOf(state, c);
    j["publisher"] = p.publisher;
    j["origin"] = static_cast<int>(p.origin);
    separators.push_back(std::move(j));
  }
  json priors = json::array();
  for (const AttitudePrior& a : sub.inner.attitude_priors()) {
    priors.push_back({a.pose, {a.up_in_pose.x(), a.up_in_pose.y(), a.up_in_pose.z()}, a.information});
  }
  const json j = {{"version", kFormatVersion},
                  {"incarnation", state.incarnation},
                  {"source", state.source},
                  {"played_until_s", state.played_until_s},
                  {"robot", sub.robot},
                  {"team", std::vector<RobotId>(state.team.begin(), state.team.end())},
                  {"poses", poses},
                  {"inner", inner},
                  {"fixed", std::vector<Key>(sub.inner.fixed().begin(), sub.inner.fixed().end())},
                  {"attitude_priors", priors},
                  {"separators", separators}};
  return WriteFileAtomically(path, j.dump() + "\n");
}

StatusOr<PeerState> LoadPeerState(const std::string& path) {
  if (!std::filesystem::exists(path)) return NotFound(path + " does not exist");
  auto text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  try {
    const json j = json::parse(*text);
    const int version = Integer<int>(j.at("version"), "version");
    if (version != kFormatVersion && version != 1) {
      return InvalidArgument(fmt::format("{}: state format version {} (expected {})", path, version, kFormatVersion));
    }
    PeerState state;
    state.incarnation = Integer<std::uint32_t>(j.at("incarnation"), "incarnation");
    if (j.contains("source") && !j.at("source").is_string()) return InvalidArgument(path + ": source is not a string");
    state.source = j.value("source", std::string());
    state.played_until_s = j.value("played_until_s", -1.0);
    if (!std::isfinite(state.played_until_s)) return InvalidArgument(path + ": played_until_s is not finite");
    for (const auto& r : j.at("team")) state.team.insert(RobotIdFrom(r, "team robot"));
    auto sub = SubgraphFromJson(j);
    if (!sub.ok()) return InvalidArgument(path + ": " + sub.status().message());
    state.problem = std::move(*sub);
    Status provenance = version == 1 ? LegacyProvenance(j, &state) : ProvenanceFromJson(j.at("separators"), &state);
    if (!provenance.ok()) return InvalidArgument(path + ": " + provenance.message());
    return state;
  } catch (const std::exception& e) {
    return InvalidArgument(fmt::format("{}: malformed state: {}", path, e.what()));
  }
}

}  // namespace cmap::peers

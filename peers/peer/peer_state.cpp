#include "peers/peer/peer_state.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "graph/information.h"
#include "io/trajectory_io.h"

namespace cmap::peers {
namespace {

using nlohmann::json;

constexpr int kFormatVersion = 1;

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
  c.from = j.at("from").get<Key>();
  c.to = j.at("to").get<Key>();
  const int kind = j.at("kind").get<int>();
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
  sub.robot = j.at("robot").get<RobotId>();
  for (const auto& p : j.at("poses")) {
    CMAP_RETURN_IF_ERROR(sub.inner.AddPose(p.at(0).get<Key>(), PoseFromJson(p.at(1))));
  }
  for (const auto& c : j.at("inner")) CMAP_RETURN_IF_ERROR(sub.inner.AddConstraint(ConstraintFromJson(c)));
  for (const auto& k : j.at("fixed")) CMAP_RETURN_IF_ERROR(sub.inner.SetFixed(k.get<Key>()));
  for (const auto& a : j.value("attitude_priors", json::array())) {
    AttitudePrior prior;
    prior.pose = a.at(0).get<Key>();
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
    if (sub.inner.HasPose(s.from) == sub.inner.HasPose(s.to)) {
      return InvalidArgument(fmt::format("separator {}->{} does not join one own vertex to "
                                         "another robot's", KeyToString(s.from), KeyToString(s.to)));
    }
    sub.separators.push_back(s);
  }
  return sub;
}

}  // namespace

Status SavePeerState(const std::string& path, const PeerState& state) {
  const RobotSubgraph& sub = state.problem;
  json poses = json::array(), inner = json::array(), separators = json::array();
  for (const auto& [key, pose] : sub.inner.poses()) poses.push_back({key, PoseToJson(pose)});
  for (const auto& c : sub.inner.constraints()) inner.push_back(ConstraintToJson(c));
  for (const auto& c : sub.separators) separators.push_back(ConstraintToJson(c));
  json priors = json::array();
  for (const AttitudePrior& a : sub.inner.attitude_priors()) {
    priors.push_back({a.pose, {a.up_in_pose.x(), a.up_in_pose.y(), a.up_in_pose.z()}, a.information});
  }
  const json j = {{"version", kFormatVersion},
                  {"incarnation", state.incarnation},
                  {"received_separators", state.received_separators},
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
    if (j.at("version").get<int>() != kFormatVersion) {
      return InvalidArgument(fmt::format("{}: state format version {} (expected {})", path,
                                         j.at("version").get<int>(), kFormatVersion));
    }
    PeerState state;
    state.incarnation = j.at("incarnation").get<std::uint32_t>();
    state.received_separators = j.at("received_separators").get<int>();
    state.played_until_s = j.value("played_until_s", -1.0);
    if (!std::isfinite(state.played_until_s)) return InvalidArgument(path + ": played_until_s is not finite");
    for (const auto& r : j.at("team")) state.team.insert(r.get<RobotId>());
    auto sub = SubgraphFromJson(j);
    if (!sub.ok()) return InvalidArgument(path + ": " + sub.status().message());
    state.problem = std::move(*sub);
    return state;
  } catch (const std::exception& e) {
    return InvalidArgument(fmt::format("{}: malformed state: {}", path, e.what()));
  }
}

}  // namespace cmap::peers

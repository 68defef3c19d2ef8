#include "peers/dds/conversions.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "graph/information.h"

namespace cmap::peers {
namespace {

using consensus::Phase;

bool AllFinite(const auto& values) {
  return std::all_of(values.begin(), values.end(), [](auto v) { return std::isfinite(v); });
}

idl::Pose PoseToIdl(const Pose3& pose) {
  idl::Pose out;
  out.translation_m({pose.translation.x(), pose.translation.y(), pose.translation.z()});
  const auto& q = pose.rotation;
  out.rotation_xyzw({q.x(), q.y(), q.z(), q.w()});
  return out;
}

Pose3 PoseFromValues(const double* t, const double* q_xyzw) {
  return Pose3(Eigen::Quaterniond(q_xyzw[3], q_xyzw[0], q_xyzw[1], q_xyzw[2]),
               Eigen::Vector3d(t[0], t[1], t[2]));
}

StatusOr<Pose3> PoseFromIdl(const idl::Pose& pose, const char* what) {
  const Pose3 out = PoseFromValues(pose.translation_m().data(), pose.rotation_xyzw().data());
  if (Status s = ValidatePose(out); !s.ok()) {
    return InvalidArgument(fmt::format("{}: {}", what, s.message()));
  }
  return out.Normalized();
}

Status CheckRobot(int robot, const ValidationContext& context, const char* what) {
  if (robot < 0 || robot >= kMaxRobots || !context.IsKnown(robot)) {
    return InvalidArgument(fmt::format("{} {} is not a robot of this team", what, robot));
  }
  return Status::Ok();
}

// The sender of a consensus message: known, and not this peer (its own
// samples never reach here; a foreign one claiming its id is forged).
Status CheckSender(int sender, const ValidationContext& context) {
  CMAP_RETURN_IF_ERROR(CheckRobot(sender, context, "sender"));
  if (sender == context.self) {
    return InvalidArgument(fmt::format("sender {} claims to be this robot", sender));
  }
  return Status::Ok();
}

idl::RoundHeader HeaderToIdl(const consensus::Header& h) {
  idl::RoundHeader out;
  out.incarnation(h.incarnation);
  out.round(h.round);
  out.phase(static_cast<std::uint8_t>(h.phase));
  out.sweep(h.sweep);
  return out;
}

StatusOr<consensus::Header> HeaderFromIdl(int sender, const idl::RoundHeader& h,
                                          const ValidationContext& context) {
  CMAP_RETURN_IF_ERROR(CheckSender(sender, context));
  if (h.incarnation() == 0) return InvalidArgument("incarnation 0 (incarnations start at 1)");
  if (h.phase() < static_cast<std::uint8_t>(Phase::kRotation) ||
      h.phase() > static_cast<std::uint8_t>(Phase::kDone)) {
    return InvalidArgument(fmt::format("unknown phase {}", h.phase()));
  }
  consensus::Header out;
  out.sender = sender;
  out.incarnation = h.incarnation();
  out.round = h.round();
  out.phase = static_cast<Phase>(h.phase());
  out.sweep = h.sweep();
  return out;
}

void Append(const Eigen::Matrix3d& R, std::vector<double>* flat) {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) flat->push_back(R(r, c));
  }
}
void Append(const Vector6d& xi, std::vector<double>* flat) {
  flat->insert(flat->end(), xi.data(), xi.data() + 6);
}
void Append(const Pose3& T, std::vector<double>* flat) {
  const auto& t = T.translation;
  const auto& q = T.rotation;
  flat->insert(flat->end(), {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()});
}

// Flattens keyed values into the two sequences of an estimate message.
template <typename IdlMessage, typename PlainMessage>
IdlMessage PackEstimates(const PlainMessage& m, std::uint16_t destination,
                         std::vector<double>& (IdlMessage::*flat_member)()) {
  IdlMessage out;
  out.sender(static_cast<std::uint16_t>(m.header.sender));
  out.destination(destination);
  out.header(HeaderToIdl(m.header));
  std::vector<double>& flat = (out.*flat_member)();
  for (const auto& [key, value] : m.values) {
    out.keys().push_back(key);
    Append(value, &flat);
  }
  return out;
}

// Sizes, finiteness, and keys: each a distinct vertex of the sender.
Status CheckEstimateLayout(int sender, const std::vector<std::uint64_t>& keys,
                           const std::vector<double>& flat, std::size_t per_key) {
  if (flat.size() != keys.size() * per_key) {
    return InvalidArgument(fmt::format("{} values for {} keys (expected {} per key)", flat.size(),
                                       keys.size(), per_key));
  }
  if (!AllFinite(flat)) return InvalidArgument("non-finite value");
  std::set<Key> seen;
  for (Key key : keys) {
    if (KeyRobot(key) != sender) {
      return InvalidArgument(fmt::format("key {} is not a vertex of sender {}", KeyToString(key),
                                         sender));
    }
    if (!seen.insert(key).second) {
      return InvalidArgument(fmt::format("key {} appears twice", KeyToString(key)));
    }
  }
  return Status::Ok();
}

// Decodes a validated estimate message; `decode` reads per_key doubles.
template <typename PlainMessage, typename IdlMessage, typename Decode>
StatusOr<PlainMessage> UnpackEstimates(const IdlMessage& m, const std::vector<double>& flat,
                                       std::size_t per_key, const ValidationContext& context,
                                       Decode decode) {
  auto header = HeaderFromIdl(m.sender(), m.header(), context);
  if (!header.ok()) return header.status();
  CMAP_RETURN_IF_ERROR(CheckEstimateLayout(m.sender(), m.keys(), flat, per_key));
  PlainMessage out;
  out.header = *header;
  out.values.reserve(m.keys().size());
  for (std::size_t i = 0; i < m.keys().size(); ++i) {
    auto value = decode(flat.data() + i * per_key);
    if (!value.ok()) {
      return InvalidArgument(fmt::format("key {}: {}", KeyToString(m.keys()[i]),
                                         value.status().message()));
    }
    out.values.emplace_back(m.keys()[i], *value);
  }
  return out;
}

}  // namespace

bool ValidationContext::IsKnown(RobotId robot) const {
  return known_robots.empty() ? (robot >= 0 && robot < kMaxRobots) : known_robots.count(robot) > 0;
}

idl::RotationEstimates ToIdl(const consensus::RotationEstimates& m, std::uint16_t destination) {
  return PackEstimates<idl::RotationEstimates>(m, destination, &idl::RotationEstimates::rotations);
}
idl::PoseUpdates ToIdl(const consensus::PoseUpdates& m, std::uint16_t destination) {
  return PackEstimates<idl::PoseUpdates>(m, destination, &idl::PoseUpdates::updates);
}
idl::PoseEstimates ToIdl(const consensus::PoseEstimates& m, std::uint16_t destination) {
  return PackEstimates<idl::PoseEstimates>(m, destination, &idl::PoseEstimates::poses);
}

idl::PeerStatus ToIdl(const consensus::PeerStatus& m, std::uint16_t destination) {
  idl::PeerStatus out;
  out.sender(static_cast<std::uint16_t>(m.header.sender));
  out.destination(destination);
  out.header(HeaderToIdl(m.header));
  out.change(m.change);
  out.cost(m.cost);
  out.converged(m.converged);
  out.warm(m.warm);
  out.anchored(m.anchored);
  out.num_poses(m.num_poses);
  out.num_separators(m.num_separators);
  for (const auto& [robot, count] : m.neighbours) {
    out.neighbour_robots().push_back(static_cast<std::uint16_t>(robot));
    out.neighbour_separators().push_back(count);
  }
  return out;
}

StatusOr<consensus::RotationEstimates> FromIdl(const idl::RotationEstimates& m,
                                               const ValidationContext& context) {
  return UnpackEstimates<consensus::RotationEstimates>(
      m, m.rotations(), 9, context, [](const double* v) -> StatusOr<Eigen::Matrix3d> {
        return Eigen::Matrix3d(Eigen::Matrix<double, 3, 3, Eigen::RowMajor>(v));
      });
}

StatusOr<consensus::PoseUpdates> FromIdl(const idl::PoseUpdates& m,
                                         const ValidationContext& context) {
  return UnpackEstimates<consensus::PoseUpdates>(
      m, m.updates(), 6, context, [](const double* v) -> StatusOr<Vector6d> {
        return Vector6d(Eigen::Map<const Vector6d>(v));
      });
}

StatusOr<consensus::PoseEstimates> FromIdl(const idl::PoseEstimates& m,
                                           const ValidationContext& context) {
  return UnpackEstimates<consensus::PoseEstimates>(
      m, m.poses(), 7, context, [](const double* v) -> StatusOr<Pose3> {
        const Pose3 pose = PoseFromValues(v, v + 3);
        CMAP_RETURN_IF_ERROR(ValidatePose(pose));
        return pose.Normalized();
      });
}

StatusOr<consensus::PeerStatus> FromIdl(const idl::PeerStatus& m,
                                        const ValidationContext& context) {
  auto header = HeaderFromIdl(m.sender(), m.header(), context);
  if (!header.ok()) return header.status();
  if (!std::isfinite(m.change()) || m.change() < 0.0) {
    return InvalidArgument(fmt::format("change {} is not a finite non-negative number", m.change()));
  }
  if (!std::isfinite(m.cost()) || m.cost() < 0.0) {
    return InvalidArgument(fmt::format("cost {} is not a finite non-negative number", m.cost()));
  }
  if (m.neighbour_robots().size() != m.neighbour_separators().size()) {
    return InvalidArgument(fmt::format("{} neighbour robots but {} separator counts",
                                       m.neighbour_robots().size(),
                                       m.neighbour_separators().size()));
  }
  consensus::PeerStatus out;
  out.header = *header;
  out.change = m.change();
  out.cost = m.cost();
  out.converged = m.converged();
  out.warm = m.warm();
  out.anchored = m.anchored();
  out.num_poses = m.num_poses();
  out.num_separators = m.num_separators();
  std::set<RobotId> seen;
  for (std::size_t i = 0; i < m.neighbour_robots().size(); ++i) {
    const int robot = m.neighbour_robots()[i];
    CMAP_RETURN_IF_ERROR(CheckRobot(robot, context, "neighbour"));
    if (robot == out.header.sender || !seen.insert(robot).second) {
      return InvalidArgument(fmt::format("neighbour {} listed twice or is the sender", robot));
    }
    out.neighbours.emplace_back(robot, m.neighbour_separators()[i]);
  }
  return out;
}

idl::CoarseContributions ToIdl(const consensus::CoarseContribution& m, std::uint16_t destination) {
  idl::CoarseContributions out;
  out.sender(static_cast<std::uint16_t>(m.header.sender));
  out.destination(destination);
  out.header(HeaderToIdl(m.header));
  out.pinned(m.pinned);
  for (const auto& b : m.hessian) {
    out.block_rows().push_back(b.row);
    out.block_cols().push_back(b.col);
    const Eigen::Matrix<double, 6, 6, Eigen::RowMajor> H = b.H;
    out.hessian().insert(out.hessian().end(), H.data(), H.data() + 36);
  }
  for (const auto& [variable, g] : m.gradient) {
    out.gradient_keys().push_back(variable);
    Append(g, &out.gradient());
  }
  return out;
}

StatusOr<consensus::CoarseContribution> FromIdl(const idl::CoarseContributions& m,
                                                const ValidationContext& context) {
  auto header = HeaderFromIdl(m.sender(), m.header(), context);
  if (!header.ok()) return header.status();
  if (header->phase != Phase::kRefine || header->sweep == 0) {
    return InvalidArgument(fmt::format("coarse contribution in phase {} sweep {}",
                                       PhaseName(header->phase), header->sweep));
  }
  const std::size_t blocks = m.block_rows().size(), entries = m.gradient_keys().size();
  if (m.block_cols().size() != blocks || m.hessian().size() != 36 * blocks ||
      m.gradient().size() != 6 * entries) {
    return InvalidArgument(fmt::format("{} block rows, {} block cols, {} hessian values, {} gradient "
                                       "keys, {} gradient values", blocks, m.block_cols().size(),
                                       m.hessian().size(), entries, m.gradient().size()));
  }
  if (!AllFinite(m.hessian()) || !AllFinite(m.gradient())) return InvalidArgument("non-finite value");
  const RobotId sender = header->sender;
  auto check = [&](Key v, const char* what) -> Status {
    const auto robot = KeyRobot(v);
    if (!robot) return InvalidArgument(fmt::format("{} {} names no robot", what, v));
    return CheckRobot(*robot, context, what);
  };
  consensus::CoarseContribution out;
  out.header = *header;
  for (Key v : m.pinned()) {
    CMAP_RETURN_IF_ERROR(check(v, "pinned variable"));
    if (KeyRobot(v) != sender) return InvalidArgument(fmt::format("pinned {} is not the sender's", KeyToString(v)));
    out.pinned.push_back(v);
  }
  std::set<std::pair<Key, Key>> seen_blocks;
  for (std::size_t i = 0; i < blocks; ++i) {
    const Key row = m.block_rows()[i], col = m.block_cols()[i];
    CMAP_RETURN_IF_ERROR(check(row, "block row"));
    CMAP_RETURN_IF_ERROR(check(col, "block col"));
    const bool involves_sender = KeyRobot(row) == sender || KeyRobot(col) == sender;
    if (row > col || (row != col && !involves_sender) || !seen_blocks.insert({row, col}).second) {
      return InvalidArgument(fmt::format("block ({}, {}) is repeated, below the diagonal, or off the "
                                         "diagonal without the sender", KeyToString(row), KeyToString(col)));
    }
    const Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> H(m.hessian().data() + 36 * i);
    out.hessian.push_back({row, col, Matrix6d(H)});
  }
  std::set<Key> seen;
  for (std::size_t i = 0; i < entries; ++i) {
    const Key v = m.gradient_keys()[i];
    CMAP_RETURN_IF_ERROR(check(v, "gradient variable"));
    if (!seen.insert(v).second) return InvalidArgument(fmt::format("gradient {} appears twice", KeyToString(v)));
    out.gradient.emplace_back(v, Eigen::Map<const Vector6d>(m.gradient().data() + 6 * i));
  }
  return out;
}

idl::SeparatorConstraint ToIdl(const SeparatorSample& s) {
  const PoseConstraint& c = s.constraint;
  idl::SeparatorConstraint out;
  out.from_robot(static_cast<std::uint16_t>(KeyRobot(c.from).value_or(0)));
  out.from_index(KeyIndex(c.from));
  out.to_robot(static_cast<std::uint16_t>(KeyRobot(c.to).value_or(0)));
  out.to_index(KeyIndex(c.to));
  out.publisher(static_cast<std::uint16_t>(s.publisher));
  out.T_from_to(PoseToIdl(c.T_from_to));
  const Eigen::Matrix<double, 21, 1> upper = UpperTriangle(c.information);
  std::copy(upper.data(), upper.data() + 21, out.information_upper().begin());
  out.origin(static_cast<std::uint8_t>(s.origin));
  out.score(s.score);
  return out;
}

StatusOr<SeparatorSample> FromIdl(const idl::SeparatorConstraint& s,
                                  const ValidationContext& context) {
  CMAP_RETURN_IF_ERROR(CheckRobot(s.from_robot(), context, "from robot"));
  CMAP_RETURN_IF_ERROR(CheckRobot(s.to_robot(), context, "to robot"));
  CMAP_RETURN_IF_ERROR(CheckRobot(s.publisher(), context, "publisher"));
  if (s.from_robot() == s.to_robot()) {
    return InvalidArgument(fmt::format("joins two poses of robot {}", s.from_robot()));
  }
  if (s.publisher() != s.from_robot() && s.publisher() != s.to_robot()) {
    return InvalidArgument(fmt::format("publisher {} is neither end of {} -> {}", s.publisher(),
                                       s.from_robot(), s.to_robot()));
  }
  if (s.from_index() > kIndexMask || s.to_index() > kIndexMask) {
    return InvalidArgument("pose index does not fit a key");
  }
  if (s.origin() < 1 || s.origin() > 3) return InvalidArgument(fmt::format("origin {}", s.origin()));
  if (!std::isfinite(s.score())) return InvalidArgument("non-finite score");
  auto pose = PoseFromIdl(s.T_from_to(), "T_from_to");
  if (!pose.ok()) return pose.status();
  Eigen::Matrix<double, 21, 1> upper;
  std::copy(s.information_upper().begin(), s.information_upper().end(), upper.data());
  const Matrix6d information = FromUpperTriangle(upper);
  if (Status st = CheckInformation(information); !st.ok()) {
    return InvalidArgument("information: " + st.message());
  }
  SeparatorSample out;
  out.constraint.from = MakeKey(s.from_robot(), s.from_index());
  out.constraint.to = MakeKey(s.to_robot(), s.to_index());
  out.constraint.T_from_to = *pose;
  out.constraint.information = information;
  out.constraint.kind = ConstraintKind::kSeparator;
  out.publisher = s.publisher();
  out.origin = static_cast<SeparatorOrigin>(s.origin());
  out.score = s.score();
  return out;
}

idl::Sighting ToIdl(const mapping::Sighting& s) {
  idl::Sighting out;
  out.observer(static_cast<std::uint16_t>(KeyRobot(s.observer_keyframe).value_or(0)));
  out.observer_index(KeyIndex(s.observer_keyframe));
  out.target(static_cast<std::uint16_t>(s.target));
  out.stamp_s(s.stamp_s);
  out.T_keyframe_target(PoseToIdl(s.T_keyframe_target));
  const Eigen::Matrix<double, 21, 1> upper = UpperTriangle(s.covariance);
  std::copy(upper.data(), upper.data() + 21, out.covariance_upper().begin());
  return out;
}

StatusOr<mapping::Sighting> FromIdl(const idl::Sighting& s, const ValidationContext& context) {
  CMAP_RETURN_IF_ERROR(CheckRobot(s.observer(), context, "observer"));
  CMAP_RETURN_IF_ERROR(CheckRobot(s.target(), context, "target"));
  if (s.observer() == s.target()) return InvalidArgument(fmt::format("robot {} sights itself", s.observer()));
  if (s.observer_index() > kIndexMask) return InvalidArgument("observer index does not fit a key");
  if (!std::isfinite(s.stamp_s())) return InvalidArgument("non-finite stamp");
  auto pose = PoseFromIdl(s.T_keyframe_target(), "T_keyframe_target");
  if (!pose.ok()) return pose.status();
  Eigen::Matrix<double, 21, 1> upper;
  std::copy(s.covariance_upper().begin(), s.covariance_upper().end(), upper.data());
  const Matrix6d covariance = FromUpperTriangle(upper);
  if (Status st = CheckInformation(covariance); !st.ok()) return InvalidArgument("covariance: " + st.message());
  mapping::Sighting out;
  out.observer_keyframe = MakeKey(s.observer(), s.observer_index());
  out.target = s.target();
  out.stamp_s = s.stamp_s();
  out.T_keyframe_target = *pose;
  out.covariance = covariance;
  return out;
}

idl::LandmarkSummary ToIdl(const matching::LandmarkSummary& s) {
  idl::LandmarkSummary out;
  out.robot(static_cast<std::uint16_t>(s.robot_id));
  out.keyframe(s.keyframe_id);
  out.stamp_s(s.stamp_s);
  out.T_enu_keyframe(PoseToIdl(s.T_enu_keyframe));
  out.keypoints_xyz(s.keypoints_xyz);
  out.descriptor_kind(static_cast<std::uint8_t>(s.descriptor_kind));
  out.descriptors(s.descriptors);
  return out;
}

StatusOr<matching::LandmarkSummary> FromIdl(const idl::LandmarkSummary& s,
                                            const ValidationContext& context) {
  CMAP_RETURN_IF_ERROR(CheckRobot(s.robot(), context, "robot"));
  if (s.keypoints_xyz().size() > 3 * static_cast<std::size_t>(context.max_summary_keypoints)) {
    return InvalidArgument(fmt::format("too_many_keypoints: {} floats of keypoints, at most {} keypoints",
                                       s.keypoints_xyz().size(), context.max_summary_keypoints));
  }
  if (!std::isfinite(s.stamp_s())) return InvalidArgument("non-finite stamp");
  auto pose = PoseFromIdl(s.T_enu_keyframe(), "T_enu_keyframe");
  if (!pose.ok()) return pose.status();
  matching::LandmarkSummary out;
  out.robot_id = s.robot();
  out.keyframe_id = s.keyframe();
  out.stamp_s = s.stamp_s();
  out.T_enu_keyframe = *pose;
  out.keypoints_xyz = s.keypoints_xyz();
  // An out-of-range kind is caught by ValidateSummary (dimension 0).
  out.descriptor_kind = static_cast<matching::DescriptorKind>(s.descriptor_kind());
  out.descriptors = s.descriptors();
  CMAP_RETURN_IF_ERROR(matching::ValidateSummary(out));
  return out;
}

idl::MapChunk ToIdl(const map::MapChunk& c) {
  idl::MapChunk out;
  out.robot(static_cast<std::uint16_t>(c.robot));
  out.keyframe(c.keyframe);
  out.stamp_s(c.stamp_s);
  out.voxel_size_m(c.voxel_size_m);
  const float* xyz = c.points_in_keyframe.data();
  out.points_xyz().assign(xyz, xyz + 3 * c.points_in_keyframe.cols());
  const std::uint8_t* rgb = c.rgb.data();
  out.rgb().assign(rgb, rgb + 3 * c.rgb.cols());
  return out;
}

// Named first ("unknown_robot: ..."), as map::ValidateMapChunk names its
// reasons, so the rejection log can count by reason.
StatusOr<map::MapChunk> FromIdl(const idl::MapChunk& c, const ValidationContext& context) {
  if (Status st = CheckRobot(c.robot(), context, "robot"); !st.ok()) {
    return InvalidArgument("unknown_robot: " + st.message());
  }
  if (KeyRobot(c.keyframe()) != static_cast<RobotId>(c.robot())) {
    return InvalidArgument(fmt::format("robot_key_mismatch: keyframe {} is not robot {}'s",
                                       KeyToString(c.keyframe()), c.robot()));
  }
  if (!std::isfinite(c.stamp_s())) return InvalidArgument("non_finite_stamp: the chunk's stamp");
  const std::size_t coordinates = c.points_xyz().size();
  if (coordinates % 3 != 0) {
    return InvalidArgument(fmt::format("truncated: {} point coordinates, not a multiple of 3", coordinates));
  }
  const std::size_t points = coordinates / 3;
  // Before anything is copied: an oversized chunk costs nothing more.
  if (points > static_cast<std::size_t>(context.chunk_limits.max_points)) {
    return InvalidArgument(fmt::format("too_many_points: {} points, at most {}", points,
                                       context.chunk_limits.max_points));
  }
  if (!c.rgb().empty() && c.rgb().size() != coordinates) {
    return InvalidArgument(fmt::format("rgb_size_mismatch: {} colour values for {} points",
                                       c.rgb().size(), points));
  }
  map::MapChunk out;
  out.robot = c.robot();
  out.keyframe = c.keyframe();
  out.stamp_s = c.stamp_s();
  out.voxel_size_m = c.voxel_size_m();
  const auto cols = static_cast<Eigen::Index>(points);
  out.points_in_keyframe = Eigen::Map<const Eigen::Matrix3Xf>(c.points_xyz().data(), 3, cols);
  if (!c.rgb().empty()) {
    out.rgb = Eigen::Map<const Eigen::Matrix<std::uint8_t, 3, Eigen::Dynamic>>(c.rgb().data(), 3, cols);
  }
  CMAP_RETURN_IF_ERROR(map::ValidateMapChunk(out, context.chunk_limits));
  return out;
}

idl::MapTrajectory ToIdl(const MapTrajectory& t) {
  idl::MapTrajectory out;
  out.robot(static_cast<std::uint16_t>(t.robot));
  out.incarnation(t.incarnation);
  out.round(t.round);
  out.publication(t.publication);
  out.num_separators(t.num_separators);
  out.keys().reserve(t.T_team_keyframe.size());
  out.poses().reserve(7 * t.T_team_keyframe.size());
  for (const auto& [key, pose] : t.T_team_keyframe) {
    out.keys().push_back(key);
    Append(pose, &out.poses());
  }
  for (const auto& [key, pose] : t.T_team_keyframe) {  // one per key, or none
    const auto it = t.stamp_s.find(key);
    if (it == t.stamp_s.end()) {
      out.stamps_s().clear();
      break;
    }
    out.stamps_s().push_back(it->second);
  }
  return out;
}

StatusOr<MapTrajectory> FromIdl(const idl::MapTrajectory& t, const ValidationContext& context) {
  if (Status st = CheckRobot(t.robot(), context, "robot"); !st.ok()) {
    return InvalidArgument("unknown_robot: " + st.message());
  }
  if (t.incarnation() == 0) return InvalidArgument("invalid_header: incarnation 0 (incarnations start at 1)");
  if (t.poses().size() != 7 * t.keys().size()) {
    return InvalidArgument(fmt::format("truncated: {} pose values for {} keys (7 per key)",
                                       t.poses().size(), t.keys().size()));
  }
  if (t.keys().size() > static_cast<std::size_t>(context.max_trajectory_keys)) {
    return InvalidArgument(fmt::format("too_many_keys: {} keys, at most {}", t.keys().size(),
                                       context.max_trajectory_keys));
  }
  if (!t.stamps_s().empty() && t.stamps_s().size() != t.keys().size()) {
    return InvalidArgument(fmt::format("truncated: {} stamps for {} keys (none, or one per key)",
                                       t.stamps_s().size(), t.keys().size()));
  }
  if (!AllFinite(t.stamps_s())) return InvalidArgument("non_finite_stamp: a keyframe's stamp");
  MapTrajectory out;
  out.robot = t.robot();
  out.incarnation = t.incarnation();
  out.round = t.round();
  out.publication = t.publication();
  out.num_separators = t.num_separators();
  for (std::size_t i = 0; i < t.keys().size(); ++i) {
    const Key key = t.keys()[i];
    if (KeyRobot(key) != out.robot) {
      return InvalidArgument(fmt::format("robot_key_mismatch: key {} is not robot {}'s",
                                         KeyToString(key), out.robot));
    }
    const double* v = t.poses().data() + 7 * i;
    const Pose3 pose = PoseFromValues(v, v + 3);
    CMAP_RETURN_IF_ERROR(map::ValidatePose(pose, "keyframe " + KeyToString(key)));
    if (!out.T_team_keyframe.emplace(key, pose.Normalized()).second) {
      return InvalidArgument(fmt::format("duplicate_key: key {} appears twice", KeyToString(key)));
    }
    if (!t.stamps_s().empty()) out.stamp_s.emplace(key, t.stamps_s()[i]);
  }
  return out;
}

idl::OdometryChain ToIdl(const OdometryChainSample& c) {
  idl::OdometryChain out;
  out.robot(static_cast<std::uint16_t>(c.chain.robot));
  out.incarnation(c.incarnation);
  out.publication(c.publication);
  out.keys(std::vector<std::uint64_t>(c.chain.keys.begin(), c.chain.keys.end()));
  out.steps().reserve(c.chain.steps.size());
  for (const PoseConstraint& step : c.chain.steps) {
    idl::OdometryStep s;
    s.from_key(step.from);
    s.to_key(step.to);
    s.T_from_to(PoseToIdl(step.T_from_to));
    const Eigen::Matrix<double, 21, 1> upper = UpperTriangle(step.information);
    std::copy(upper.data(), upper.data() + 21, s.information_upper().begin());
    out.steps().push_back(std::move(s));
  }
  return out;
}

StatusOr<OdometryChainSample> FromIdl(const idl::OdometryChain& c, const ValidationContext& context) {
  if (Status st = CheckRobot(c.robot(), context, "robot"); !st.ok()) {
    return InvalidArgument("unknown_robot: " + st.message());
  }
  if (c.incarnation() == 0) return InvalidArgument("invalid_header: incarnation 0 (incarnations start at 1)");
  if (c.keys().size() > static_cast<std::size_t>(context.max_trajectory_keys) || c.steps().size() > c.keys().size()) {
    return InvalidArgument(fmt::format("too_many_keys: {} keys and {} steps, at most {} keys and a step fewer",
                                       c.keys().size(), c.steps().size(), context.max_trajectory_keys));
  }
  OdometryChainSample out;
  out.incarnation = c.incarnation();
  out.publication = c.publication();
  out.chain.robot = c.robot();
  out.chain.keys.assign(c.keys().begin(), c.keys().end());
  for (const idl::OdometryStep& s : c.steps()) {
    PoseConstraint step;
    step.from = s.from_key();
    step.to = s.to_key();
    step.kind = ConstraintKind::kOdometry;
    auto pose = PoseFromIdl(s.T_from_to(), "odometry step");
    if (!pose.ok()) return InvalidArgument("invalid_pose: " + pose.status().message());
    step.T_from_to = *pose;
    Eigen::Matrix<double, 21, 1> upper;
    std::copy(s.information_upper().begin(), s.information_upper().end(), upper.data());
    step.information = FromUpperTriangle(upper);
    out.chain.steps.push_back(step);
  }
  if (auto built = outliers::BuildChain(out.chain); !built.ok()) {
    return InvalidArgument("invalid_chain: " + built.status().message());
  }
  return out;
}

}  // namespace cmap::peers

#include "mapping/robot_front_end.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "common/clock.h"
#include "graph/key.h"

namespace cmap::mapping {
namespace {

Matrix6d DiagonalInformation(double sigma_translation_m, double sigma_rotation_rad) {
  Vector6d d;
  d << Eigen::Vector3d::Constant(1.0 / (sigma_translation_m * sigma_translation_m)),
      Eigen::Vector3d::Constant(1.0 / (sigma_rotation_rad * sigma_rotation_rad));
  return d.asDiagonal();
}

// A cloud in the body frame from a scan in the sensor frame.
matching::PointCloud ToBody(const ScanCloud& scan, const Pose3& T_body_sensor) {
  matching::PointCloud cloud;
  const Eigen::Matrix3f R = T_body_sensor.R().cast<float>();
  const Eigen::Vector3f t = T_body_sensor.translation.cast<float>();
  cloud.points.reserve(static_cast<std::size_t>(scan.xyz.cols()));
  for (Eigen::Index i = 0; i < scan.xyz.cols(); ++i) cloud.points.push_back(R * scan.xyz.col(i) + t);
  if (scan.has_rgb()) {
    cloud.colors.reserve(cloud.points.size());
    for (Eigen::Index i = 0; i < scan.rgb.cols(); ++i) {
      cloud.colors.push_back({scan.rgb(0, i), scan.rgb(1, i), scan.rgb(2, i)});
    }
  }
  cloud.sensor_origin = t;
  return cloud;
}

// Appends `cloud` (frame b) to `out` (frame a), colours and all.
void AppendTransformed(const matching::PointCloud& cloud, const Pose3& T_a_b, matching::PointCloud* out) {
  const Eigen::Matrix3f R = T_a_b.R().cast<float>();
  const Eigen::Vector3f t = T_a_b.translation.cast<float>();
  for (const Eigen::Vector3f& p : cloud.points) out->points.push_back(R * p + t);
  out->colors.insert(out->colors.end(), cloud.colors.begin(), cloud.colors.end());
}

// The vertex index of `stamp_s` on the keyframe_period_s grid, or nullopt
// when it is more than 1 ms off it (the simulator's detection tolerance), so
// a detection between two vertices is never pinned to the nearer one.
std::optional<std::uint64_t> GridIndex(double stamp_s, double period_s) {
  const double cell = stamp_s / period_s;
  if (!(cell >= 0.0) || std::abs(cell - std::round(cell)) * period_s > 1e-3) return std::nullopt;
  return static_cast<std::uint64_t>(std::llround(cell));
}

// Whether `measured` lies within the translation and rotation bounds of `expected`.
bool WithinGate(const Pose3& measured, const Pose3& expected, double gate_m, double gate_rad) {
  return TranslationDistance(measured, expected) <= gate_m && RotationAngle(measured, expected) <= gate_rad;
}

}  // namespace

bool FrontEndOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* field) {
    if (why) *why = fmt::format("front_end.{} must be positive", field);
    return false;
  };
  if (!(keyframe_period_s > 0)) return fail("keyframe_period_s");
  if (!(odometry_translation_sigma_per_m > 0)) return fail("odometry_translation_sigma_per_m");
  if (!(odometry_min_translation_sigma_m > 0)) return fail("odometry_min_translation_sigma_m");
  if (!(odometry_rotation_sigma_per_m > 0)) return fail("odometry_rotation_sigma_per_m");
  if (!(odometry_min_rotation_sigma_rad > 0)) return fail("odometry_min_rotation_sigma_rad");
  if (!(attitude_prior_sigma_rad >= 0 && attitude_prior_sigma_rad < 1)) {
    if (why) *why = "front_end.attitude_prior_sigma_rad must be in [0, 1) (0: no attitude priors)";
    return false;
  }
  if (!(submap_spacing_m > 0)) return fail("submap_spacing_m");
  if (!(submap_length_m > 0)) return fail("submap_length_m");
  if (!(loop_min_path_m > 0)) return fail("loop_min_path_m");
  if (!(loop_gate_m > 0)) return fail("loop_gate_m");
  if (!(loop_gate_fraction >= 0)) return fail("loop_gate_fraction");
  if (!(loop_gate_rad > 0)) return fail("loop_gate_rad");
  if (!(loop_gate_rad_per_m >= 0)) return fail("loop_gate_rad_per_m");
  if (!(team_gate_m > 0)) return fail("team_gate_m");
  if (!(team_gate_rad > 0)) return fail("team_gate_rad");
  std::string inner;
  if (!scan_odometry.IsValid(why)) return false;
  if (!matching.IsValid(&inner)) {
    if (why) *why = "front_end.matching: " + inner;
    return false;
  }
  return true;
}

StatusOr<std::unique_ptr<RobotFrontEnd>> RobotFrontEnd::Create(const Dataset& dataset,
                                                               const std::string& robot_name,
                                                               const FrontEndOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument(why);
  std::map<std::string, RobotId> ids;
  const RobotDataset* robot = nullptr;
  for (const RobotDataset& r : dataset.robots) {
    ids[r.name] = r.id;
    if (r.name == robot_name) robot = &r;
  }
  if (robot == nullptr) return NotFound(fmt::format("dataset {} has no robot '{}'", dataset.name, robot_name));
  if (robot->scan_paths.empty()) return InvalidArgument(fmt::format("robot '{}' has no scans", robot_name));
  if (robot->id < 0 || robot->id >= kMaxRobots) {
    return InvalidArgument(fmt::format("robot '{}' has id {}, outside [0, {})", robot_name, robot->id, kMaxRobots));
  }
  auto matcher = matching::SubmapMatcher::Create(options.matching, static_cast<std::uint32_t>(robot->id));
  if (!matcher.ok()) return matcher.status();
  return std::unique_ptr<RobotFrontEnd>(new RobotFrontEnd(options, *robot, std::move(ids), std::move(*matcher)));
}

RobotFrontEnd::RobotFrontEnd(const FrontEndOptions& options, RobotDataset robot,
                             std::map<std::string, RobotId> ids,
                             std::unique_ptr<matching::SubmapMatcher> matcher)
    : options_(options),
      robot_(std::move(robot)),
      robot_ids_(std::move(ids)),
      robot_id_(robot_.id),
      matcher_(std::move(matcher)) {
  subgraph_.robot = robot_id_;
}

Key RobotFrontEnd::VertexKey(int vertex) const {
  return MakeKey(robot_id_, vertices_[static_cast<std::size_t>(vertex)].index);
}

// Step 1: the scans whose stamps fall on the keyframe_period_s grid (within
// 1 ms, the tolerance the simulator's detections use).
void RobotFrontEnd::SelectVertices() {
  double path_m = 0.0;
  const Pose3* previous = nullptr;
  for (std::size_t i = 0; i < robot_.odometry.size(); ++i) {
    const StampedPose& p = robot_.odometry[i];
    if (previous) path_m += (p.T_world_body.translation - previous->translation).norm();
    previous = &p.T_world_body;
    const auto index = GridIndex(p.stamp_s, options_.keyframe_period_s);
    if (!index || vertex_by_index_.count(*index)) continue;
    vertex_by_index_[*index] = static_cast<int>(vertices_.size());
    vertices_.push_back({*index, static_cast<int>(i), p.stamp_s, path_m, p.T_world_body});
  }
  stats_.vertices = static_cast<int>(vertices_.size());
}

// The wheel increments, with a noise that grows with the distance driven.
void RobotFrontEnd::WheelIncrements() {
  increments_.assign(vertices_.size(), Increment{});
  for (std::size_t v = 1; v < vertices_.size(); ++v) {
    const Vertex& a = vertices_[v - 1];
    const Vertex& b = vertices_[v];
    const double d = b.path_m - a.path_m;
    increments_[v].T_previous_current = a.T_odom_body.Inverse() * b.T_odom_body;
    increments_[v].information = DiagonalInformation(
        std::max(options_.odometry_min_translation_sigma_m, options_.odometry_translation_sigma_per_m * d),
        std::max(options_.odometry_min_rotation_sigma_rad, options_.odometry_rotation_sigma_per_m * d));
  }
}

// The scan of `vertex` in its body frame, read once and kept while a submap
// or the scan-odometry map may still use it: scans more than that behind
// the newest one held are dropped.
StatusOr<const matching::PointCloud*> RobotFrontEnd::CachedScan(int vertex) {
  auto cached = scan_cache_.find(vertex);
  if (cached != scan_cache_.end()) return &cached->second;
  const Vertex& v = vertices_[static_cast<std::size_t>(vertex)];
  auto scan = ReadScan(robot_.scan_paths[static_cast<std::size_t>(v.scan)]);
  if (!scan.ok()) return scan.status();
  cached = scan_cache_.emplace(vertex, ToBody(*scan, robot_.sensor.T_body_sensor)).first;
  const double keep_m = std::max(options_.submap_length_m,
                                 options_.scan_odometry.enabled ? options_.scan_odometry.map_length_m : 0.0);
  const double newest_m = vertices_[static_cast<std::size_t>(scan_cache_.rbegin()->first)].path_m;
  while (newest_m - vertices_[static_cast<std::size_t>(scan_cache_.begin()->first)].path_m > keep_m) {
    scan_cache_.erase(scan_cache_.begin());
  }
  return &cached->second;
}

// Step 1b: increment v registered too, fused, and vertex v's dead
// reckoning moved to the fused chain. The target is a local map, the scans
// of the last scan_odometry.map_length_m of driving before v placed by that
// chain in the frame of the newest of them: one 16-beam revolution alone
// overlaps the next too little. A vertex whose scan cannot be read or
// registered keeps its wheel increment.
void RobotFrontEnd::ScanOdometryStep(std::size_t v) {
  const double cpu0 = ThreadCpuSeconds();
  auto scan = CachedScan(static_cast<int>(v));  // the first scan is only held, for the next
  if (v > 0) {
    vertices_[v].T_odom_body = vertices_[v - 1].T_odom_body * increments_[v].T_previous_current;
    const bool fused = scan.ok() && RegisterIncrement(v, **scan);
    ++(fused ? stats_.scan_odometry_fused : stats_.scan_odometry_refused);
  }
  stats_.scan_odometry_cpu_s += ThreadCpuSeconds() - cpu0;
}

// Registers vertex v's scan to the local map of the held scans before it
// and, when accepted, fuses the measured increment v-1 -> v into
// increments_[v] and moves vertex v's dead-reckoning pose with it.
bool RobotFrontEnd::RegisterIncrement(std::size_t v, const matching::PointCloud& scan) {
  const auto end = scan_cache_.lower_bound(static_cast<int>(v));
  if (end == scan_cache_.begin()) return false;
  const std::size_t a = static_cast<std::size_t>(std::prev(end)->first);  // the local map's frame
  const Pose3 T_a_odom = vertices_[a].T_odom_body.Inverse();
  matching::PointCloud map;
  for (auto it = scan_cache_.begin(); it != end; ++it) {
    const Vertex& u = vertices_[static_cast<std::size_t>(it->first)];
    if (vertices_[a].path_m - u.path_m > options_.scan_odometry.map_length_m) continue;
    AppendTransformed(it->second, T_a_odom * u.T_odom_body, &map);
  }
  map.sensor_origin = std::prev(end)->second.sensor_origin;
  auto target = ScanSurface(map, options_.matching.preprocess);
  auto source = ScanSurface(scan, options_.matching.preprocess);
  if (!target.ok() || !source.ok()) return false;
  const matching::IcpTarget icp_target(std::move(*target));
  const Pose3 T_a_v_wheel = T_a_odom * vertices_[v].T_odom_body;
  const ScanRegistration r = RegisterConsecutive(icp_target, *source, T_a_v_wheel, options_.scan_odometry,
                                                 options_.matching.icp, options_.matching.constraint);
  if (!r.accepted) return false;
  const Pose3 T_previous_a = vertices_[v - 1].T_odom_body.Inverse() * vertices_[a].T_odom_body;
  const FusedIncrement f = FuseIncrements(increments_[v].T_previous_current, increments_[v].information,
                                          T_previous_a * r.T_previous_current, r.information);
  increments_[v] = {f.T_previous_current, f.information};
  vertices_[v].T_odom_body = vertices_[v - 1].T_odom_body * f.T_previous_current;
  return true;
}

// Vertex v at its predicted pose, joined to v-1 by its increment.
Status RobotFrontEnd::AddVertex(std::size_t v, const std::map<Key, Pose3>& estimate) {
  const int vi = static_cast<int>(v);
  CMAP_RETURN_IF_ERROR(subgraph_.inner.AddPose(VertexKey(vi), Predicted(vi, estimate)));
  if (options_.attitude_prior_sigma_rad > 0) {
    // The raw odometry sample's tilt: scan odometry may have moved the vertex's chain, not its IMU.
    const Pose3& T_odom_body = robot_.odometry[static_cast<std::size_t>(vertices_[v].scan)].T_world_body;
    AttitudePrior prior;
    prior.pose = VertexKey(vi);
    prior.up_in_pose = T_odom_body.rotation.conjugate() * Eigen::Vector3d::UnitZ();
    prior.information = 1.0 / (options_.attitude_prior_sigma_rad * options_.attitude_prior_sigma_rad);
    CMAP_RETURN_IF_ERROR(subgraph_.inner.AddAttitudePrior(prior));
  }
  if (v == 0) return Status::Ok();
  PoseConstraint c;
  c.from = VertexKey(vi - 1);
  c.to = VertexKey(vi);
  c.T_from_to = increments_[v].T_previous_current;
  c.information = increments_[v].information;
  c.kind = ConstraintKind::kOdometry;
  return subgraph_.inner.AddConstraint(c);
}

// The newest estimated vertex at or before `vertex`, carried forward by dead
// reckoning; dead reckoning alone when nothing is estimated yet.
Pose3 RobotFrontEnd::Predicted(int vertex, const std::map<Key, Pose3>& estimate) const {
  const Vertex& v = vertices_[static_cast<std::size_t>(vertex)];
  if (estimate.empty()) return v.T_odom_body;
  for (int u = vertex; u >= 0; --u) {
    const auto it = estimate.find(VertexKey(u));
    if (it == estimate.end()) continue;
    return it->second * vertices_[static_cast<std::size_t>(u)].T_odom_body.Inverse() * v.T_odom_body;
  }
  return v.T_odom_body;
}

// Own keyframes' landmarks to where the estimate puts their vertices.
void RobotFrontEnd::MoveKeyframes(const std::map<Key, Pose3>& estimate) {
  for (const Keyframe& k : keyframes_) {
    const Key key = VertexKey(k.vertex);
    const auto it = estimate.find(key);
    if (it == estimate.end()) continue;
    (void)matcher_->UpdateKeyframePose({static_cast<std::uint32_t>(robot_id_), KeyIndex(key)}, it->second);
  }
}

// Step 4: a detection at a vertex stamp of both robots is a separator
// T_observer_target between them; its covariance comes with it.
void RobotFrontEnd::AddDetections(double until_s) {
  detection_done_.resize(robot_.detections.size(), false);
  for (std::size_t i = 0; i < robot_.detections.size(); ++i) {
    const RobotDetection& d = robot_.detections[i];
    if (detection_done_[i] || d.stamp_s > until_s) continue;
    detection_done_[i] = true;
    const auto target = robot_ids_.find(d.target);
    const auto index = GridIndex(d.stamp_s, options_.keyframe_period_s);
    Eigen::LDLT<Matrix6d> ldlt(d.covariance);
    if (target == robot_ids_.end() || target->second == robot_id_ || !index || !vertex_by_index_.count(*index) ||
        static_cast<std::size_t>(vertex_by_index_.at(*index)) >= processed_ || ldlt.info() != Eigen::Success ||
        !ldlt.isPositive()) {
      ++stats_.detections_skipped;
      continue;
    }
    PoseConstraint c;
    c.from = MakeKey(robot_id_, *index);
    c.to = MakeKey(target->second, *index);
    c.T_from_to = d.T_observer_target;
    c.information = ldlt.solve(Matrix6d::Identity());
    c.information = 0.5 * (c.information + c.information.transpose()).eval();
    c.kind = ConstraintKind::kSeparator;
    subgraph_.separators.push_back(c);
    ++stats_.detection_separators;
  }
}

// Step 2: the vertex scans of the last submap_length_m of driving, in the
// body frame of `vertex` (odometry is accurate over so short a stretch).
StatusOr<matching::PointCloud> RobotFrontEnd::BuildSubmap(int vertex) {
  const Vertex& anchor = vertices_[static_cast<std::size_t>(vertex)];
  matching::PointCloud submap;
  const Pose3 T_body_odom = anchor.T_odom_body.Inverse();
  for (int v = vertex; v >= 0; --v) {
    const Vertex& source = vertices_[static_cast<std::size_t>(v)];
    if (anchor.path_m - source.path_m > options_.submap_length_m) break;
    auto scan = CachedScan(v);
    if (!scan.ok()) return scan.status();
    AppendTransformed(**scan, T_body_odom * source.T_odom_body, &submap);
  }
  submap.sensor_origin = robot_.sensor.T_body_sensor.translation.cast<float>();
  return submap;
}

void RobotFrontEnd::AddSubmap(int vertex, const std::map<Key, Pose3>& estimate) {
  auto submap = BuildSubmap(vertex);
  matching::StageTimings timings;
  auto features = submap.ok() ? matcher_->ExtractFeatures(*submap, &timings)
                              : StatusOr<matching::ScanFeatures>(submap.status());
  stats_.features_cpu_s += timings.total_ms() / 1e3;
  if (!features.ok()) {
    ++stats_.scans_rejected;
    return;
  }
  if (options_.loop_closures) TryLoopClosure(vertex, *features, estimate);
  const Vertex& v = vertices_[static_cast<std::size_t>(vertex)];
  const auto index = KeyIndex(VertexKey(vertex));
  if (!matcher_->AddKeyframe(index, v.stamp_s, Predicted(vertex, estimate), *features).ok()) {
    ++stats_.scans_rejected;
    return;
  }
  keyframes_.push_back({vertex, std::move(*features)});
  stats_.keyframes = static_cast<int>(keyframes_.size());
}

// Step 3, against own keyframes placed by dead reckoning, or (online mode)
// where the estimate puts them, with the window at the predicted pose.
void RobotFrontEnd::TryLoopClosure(int vertex, const matching::ScanFeatures& features,
                                   const std::map<Key, Pose3>& estimate) {
  const Vertex& current = vertices_[static_cast<std::size_t>(vertex)];
  const auto old_enough = [&](const matching::KeyframeId& k) {
    if (static_cast<RobotId>(k.robot_id) != robot_id_) return false;
    const auto it = vertex_by_index_.find(k.keyframe_id);
    return it != vertex_by_index_.end() &&
           current.path_m - vertices_[static_cast<std::size_t>(it->second)].path_m >= options_.loop_min_path_m;
  };
  matching::StageTimings timings;
  const Pose3 T_current = Predicted(vertex, estimate);
  const matching::MatchConstraint m = matcher_->Match(features, T_current, &timings, old_enough);
  stats_.matching_cpu_s += timings.total_ms() / 1e3;
  ++stats_.match_terminations[matching::MatchTerminationName(m.termination)];
  if (!m.accepted() || !old_enough(m.matched_keyframe)) return;
  const int old_vertex = vertex_by_index_.at(m.matched_keyframe.keyframe_id);
  const double path = current.path_m - vertices_[static_cast<std::size_t>(old_vertex)].path_m;
  if (!WithinGate(m.T_keyframe_scan, Predicted(old_vertex, estimate).Inverse() * T_current,
                  options_.loop_gate_m + options_.loop_gate_fraction * path,
                  options_.loop_gate_rad + options_.loop_gate_rad_per_m * path)) {
    ++stats_.loop_closures_gated;
    return;
  }
  PoseConstraint c;
  c.from = MakeKey(robot_id_, m.matched_keyframe.keyframe_id);
  c.to = VertexKey(vertex);
  c.T_from_to = m.T_keyframe_scan;
  c.information = m.information;
  c.kind = ConstraintKind::kLoopClosure;
  if (subgraph_.inner.AddConstraint(c).ok()) ++stats_.loop_closures;
}

Status RobotFrontEnd::ProcessUntil(double until_s, const std::map<Key, Pose3>& estimate) {
  if (!started_) {
    SelectVertices();
    WheelIncrements();
    next_submap_m_ = options_.submap_length_m;  // the first submap needs a full length
    started_ = true;
  }
  MoveKeyframes(estimate);
  for (; processed_ < vertices_.size() && vertices_[processed_].stamp_s <= until_s; ++processed_) {
    const std::size_t v = processed_;
    if (options_.scan_odometry.enabled) ScanOdometryStep(v);
    CMAP_RETURN_IF_ERROR(AddVertex(v, estimate));
    if (vertices_[v].path_m >= next_submap_m_) {
      AddSubmap(static_cast<int>(v), estimate);
      next_submap_m_ = vertices_[v].path_m + options_.submap_spacing_m;
    }
  }
  if (options_.detections) AddDetections(until_s);
  return Status::Ok();
}

Status RobotFrontEnd::ProcessRecording() {
  return ProcessUntil(std::numeric_limits<double>::infinity(), {});
}

std::vector<matching::LandmarkSummary> RobotFrontEnd::Summaries(const std::map<Key, Pose3>& estimate) {
  MoveKeyframes(estimate);
  std::vector<matching::LandmarkSummary> out;
  for (const Keyframe& k : keyframes_) {
    const Key key = VertexKey(k.vertex);
    const matching::KeyframeId id{static_cast<std::uint32_t>(robot_id_), KeyIndex(key)};
    const Pose3* pose = matcher_->landmarks().KeyframePose(id);
    out.push_back(matching::MakeLandmarkSummary(id.robot_id, id.keyframe_id,
                                                vertices_[static_cast<std::size_t>(k.vertex)].stamp_s,
                                                pose ? *pose : Pose3(), k.features.features));
    stats_.summary_bytes += out.back().payload_bytes();
  }
  return out;
}

Status RobotFrontEnd::AddSummary(const matching::LandmarkSummary& summary) {
  if (static_cast<RobotId>(summary.robot_id) == robot_id_) {
    return InvalidArgument(fmt::format("a summary of keyframe {} claims to be robot {}'s own",
                                       summary.keyframe_id, robot_id_));
  }
  auto added = matcher_->AddSummary(summary);
  return added.ok() ? Status::Ok() : added.status();
}

std::optional<PoseConstraint> RobotFrontEnd::MatchAgainstTeam(int i, const std::map<Key, Pose3>& estimate) {
  if (i < 0 || i >= num_keyframes()) return std::nullopt;
  const Keyframe& k = keyframes_[static_cast<std::size_t>(i)];
  const Key key = VertexKey(k.vertex);
  const auto own = estimate.find(key);
  if (own == estimate.end()) return std::nullopt;
  const auto others = [&](const matching::KeyframeId& id) { return static_cast<RobotId>(id.robot_id) != robot_id_; };
  matching::StageTimings timings;
  const matching::MatchConstraint m = matcher_->Match(k.features, own->second, &timings, others);
  stats_.matching_cpu_s += timings.total_ms() / 1e3;
  ++stats_.match_terminations[matching::MatchTerminationName(m.termination)];
  if (!m.accepted() || !others(m.matched_keyframe)) return std::nullopt;
  const Pose3* T_team_matched = matcher_->landmarks().KeyframePose(m.matched_keyframe);
  if (T_team_matched == nullptr ||
      !WithinGate(m.T_keyframe_scan, T_team_matched->Inverse() * own->second, options_.team_gate_m,
                  options_.team_gate_rad)) {
    ++stats_.team_matches_gated;
    return std::nullopt;
  }
  PoseConstraint c;
  c.from = MakeKey(static_cast<RobotId>(m.matched_keyframe.robot_id), m.matched_keyframe.keyframe_id);
  c.to = key;
  c.T_from_to = m.T_keyframe_scan;
  c.information = m.information;
  c.kind = ConstraintKind::kSeparator;
  ++stats_.team_matches;
  return c;
}

}  // namespace cmap::mapping

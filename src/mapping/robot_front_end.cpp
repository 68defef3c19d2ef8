#include "mapping/robot_front_end.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "common/clock.h"
#include "io/trajectory_interpolation.h"
#include "graph/covariance.h"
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

// The information of a covariance, or nullopt when it is not positive definite or is
// singular to working precision (graph/covariance.h: an indefinite or near-singular
// covariance would poison the solve).
std::optional<Matrix6d> Information(const Matrix6d& covariance) {
  StatusOr<Matrix6d> information = InformationFromCovariance(covariance);
  if (!information.ok()) return std::nullopt;
  return *information;
}

// The covariance of A * B given each one's, for right perturbations:
// A Exp(a) B Exp(b) = A B Exp(Ad(B^-1) a) Exp(b).
Matrix6d ComposedCovariance(const Matrix6d& cov_a, const Pose3& B, const Matrix6d& cov_b) {
  const Matrix6d ad = Adjoint(B.Inverse());
  return ad * cov_a * ad.transpose() + cov_b;
}

bool Finite(const Pose3& T) { return T.translation.allFinite() && T.rotation.coeffs().allFinite(); }

// Whether `measured` lies within the translation and rotation bounds of `expected`.
bool WithinGate(const Pose3& measured, const Pose3& expected, double gate_m, double gate_rad) {
  return TranslationDistance(measured, expected) <= gate_m && RotationAngle(measured, expected) <= gate_rad;
}

}  // namespace

VertexRule VertexRuleFor(const FrontEndOptions& options, const SensorCalib& sensor) {
  VertexRule rule;
  rule.period_s = options.keyframe_period_s;
  rule.distance_m = options.keyframe_distance_m;
  rule.angle_deg = options.keyframe_angle_deg;
  rule.odometry_max_gap_s = options.odometry_max_gap_s;
  rule.slack_s = 0.25 / sensor.rate_hz;
  return rule;
}

bool FrontEndOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* field) {
    if (why) *why = fmt::format("front_end.{} must be positive", field);
    return false;
  };
  if (!(keyframe_period_s > 0)) return fail("keyframe_period_s");
  if (!(keyframe_distance_m > 0)) return fail("keyframe_distance_m");
  if (!(keyframe_angle_deg > 0)) return fail("keyframe_angle_deg");
  if (!(odometry_max_gap_s > 0)) return fail("odometry_max_gap_s");
  if (!(detection_max_offset_s > 0)) return fail("detection_max_offset_s");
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
  return CreateFor(dataset, robot_name, options, /*live=*/false);
}

StatusOr<std::unique_ptr<RobotFrontEnd>> RobotFrontEnd::CreateLive(const Dataset& dataset,
                                                                   const std::string& robot_name,
                                                                   const FrontEndOptions& options) {
  return CreateFor(dataset, robot_name, options, /*live=*/true);
}

StatusOr<std::unique_ptr<RobotFrontEnd>> RobotFrontEnd::CreateFor(const Dataset& dataset,
                                                                  const std::string& robot_name,
                                                                  const FrontEndOptions& options, bool live) {
  std::string why;
  if (!options.IsValid(&why)) return InvalidArgument(why);
  std::map<std::string, RobotId> ids;
  const RobotDataset* robot = nullptr;
  for (const RobotDataset& r : dataset.robots) {
    ids[r.name] = r.id;
    if (r.name == robot_name) robot = &r;
  }
  if (robot == nullptr) return NotFound(fmt::format("dataset {} has no robot '{}'", dataset.name, robot_name));
  if (!live && robot->scan_paths.empty()) return InvalidArgument(fmt::format("robot '{}' has no scans", robot_name));
  if (robot->id < 0 || robot->id >= kMaxRobots) {
    return InvalidArgument(fmt::format("robot '{}' has id {}, outside [0, {})", robot_name, robot->id, kMaxRobots));
  }
  auto matcher = matching::SubmapMatcher::Create(options.matching, static_cast<std::uint32_t>(robot->id));
  if (!matcher.ok()) return matcher.status();
  // Live, what was recorded is not what arrives.
  RobotDataset data = live ? WithoutRecording(*robot) : *robot;
  std::unique_ptr<RobotFrontEnd> front_end(new RobotFrontEnd(options, std::move(data), std::move(ids), std::move(*matcher)));
  if (live) {
    front_end->live_open_ = true;
    CMAP_RETURN_IF_ERROR(front_end->Plan());  // nothing to select yet: the Append calls select
  }
  return front_end;
}

RobotFrontEnd::RobotFrontEnd(const FrontEndOptions& options, RobotDataset robot,
                             std::map<std::string, RobotId> ids,
                             std::unique_ptr<matching::SubmapMatcher> matcher)
    : options_(options),
      robot_(std::move(robot)),
      robot_ids_(std::move(ids)),
      robot_id_(robot_.id),
      matcher_(std::move(matcher)),
      chooser_(VertexRuleFor(options_, robot_.sensor), std::move(robot_.odometry)) {
  robot_.odometry.clear();  // the chooser holds it
  subgraph_.robot = robot_id_;
}

Key RobotFrontEnd::VertexKey(int vertex) const {
  return MakeKey(robot_id_, vertices_[static_cast<std::size_t>(vertex)].index);
}

// Step 1: a scan becomes a vertex when the chooser says so
// (vertex_chooser.h). A scan stamped outside the odometry is skipped and
// counted; one inside a gap is an error.
Status RobotFrontEnd::SelectVertices() {
  vertices_.clear();
  vertex_by_index_.clear();
  stats_.scans_outside_odometry = 0;
  chooser_.Reset();
  for (std::size_t i = 0; i < robot_.scan_stamps.size(); ++i) {
    if (StatusOr<bool> vertex = ConsiderScan(i); !vertex.ok()) return vertex.status();
  }
  return Status::Ok();
}

// Scan i made a vertex when it is due (true); its wheel increment follows
// once the increments exist (offline they are made for every vertex at once).
StatusOr<bool> RobotFrontEnd::ConsiderScan(std::size_t i) {
  const double t = robot_.scan_stamps[i];
  VertexChoice c;
  auto verdict = chooser_.Judge(t, &c);
  if (!verdict.ok()) {
    return InvalidArgument(fmt::format("robot '{}', scan {}: {}", robot_.name, i, verdict.status().message()));
  }
  if (*verdict == VertexChooser::Verdict::kOutsideOdometry) {
    ++stats_.scans_outside_odometry;
    return false;
  }
  if (*verdict == VertexChooser::Verdict::kNotDue) return false;
  chooser_.Choose(c);
  const std::uint64_t index = vertices_.size();
  vertex_by_index_[index] = static_cast<int>(vertices_.size());
  vertices_.push_back({index, static_cast<int>(i), t, c.path_m, c.T_odom_body, c.T_odom_body});
  stats_.vertices = static_cast<int>(vertices_.size());
  if (started_) increments_.push_back(WheelIncrement(vertices_.size() - 1));
  return true;
}

std::optional<int> RobotFrontEnd::NearestVertex(double stamp_s) const {
  if (vertices_.empty()) return std::nullopt;
  const auto after = std::lower_bound(vertices_.begin(), vertices_.end(), stamp_s,
                                      [](const Vertex& v, double t) { return v.stamp_s < t; });
  auto i = static_cast<int>(after - vertices_.begin());
  if (i == static_cast<int>(vertices_.size()) ||
      (i > 0 && stamp_s - vertices_[static_cast<std::size_t>(i - 1)].stamp_s < after->stamp_s - stamp_s)) {
    --i;
  }
  return i;
}

// The odometry's uncertainty over the driving between two paths: the
// increments' per-metre sigmas, without their floor (a robot standing still
// between a detection and its vertex adds nothing).
Matrix6d RobotFrontEnd::RelativeCovariance(double path_a_m, double path_b_m) const {
  const double d = std::abs(path_b_m - path_a_m);
  const double st = options_.odometry_translation_sigma_per_m * d, sr = options_.odometry_rotation_sigma_per_m * d;
  Vector6d v;
  v << Eigen::Vector3d::Constant(st * st), Eigen::Vector3d::Constant(sr * sr);
  return v.asDiagonal();
}

std::map<Key, double> RobotFrontEnd::VertexStamps() const {
  std::map<Key, double> stamps;
  for (std::size_t v = 0; v < vertices_.size(); ++v) stamps[VertexKey(static_cast<int>(v))] = vertices_[v].stamp_s;
  return stamps;
}

// The wheel increment from vertex v-1 to v, with a noise that grows with
// the distance driven (none for the first vertex). From the recorded poses:
// live, vertex v-1 may already be on the fused chain of step 1b.
RobotFrontEnd::Increment RobotFrontEnd::WheelIncrement(std::size_t v) const {
  if (v == 0) return Increment{};
  const Vertex& a = vertices_[v - 1];
  const Vertex& b = vertices_[v];
  const double d = b.path_m - a.path_m;
  return {a.T_odom_body_wheel.Inverse() * b.T_odom_body_wheel,
          DiagonalInformation(std::max(options_.odometry_min_translation_sigma_m, options_.odometry_translation_sigma_per_m * d),
                              std::max(options_.odometry_min_rotation_sigma_rad, options_.odometry_rotation_sigma_per_m * d))};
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
    // The recorded odometry's tilt: scan odometry may have moved the vertex's chain, not its IMU.
    const Pose3& T_odom_body = vertices_[v].T_odom_body_wheel;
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
    keyframes_at_estimate_ = true;
  }
}

// Own keyframes' landmarks back where loop closures look for them.
void RobotFrontEnd::KeyframesToDeadReckoning() {
  if (!keyframes_at_estimate_) return;
  for (const Keyframe& k : keyframes_) {
    (void)matcher_->UpdateKeyframePose({static_cast<std::uint32_t>(robot_id_), KeyIndex(VertexKey(k.vertex))},
                                       vertices_[static_cast<std::size_t>(k.vertex)].T_odom_body);
  }
  keyframes_at_estimate_ = false;
}

void RobotFrontEnd::SkipDetection(const std::string& reason) {
  ++stats_.detections_skipped;
  ++stats_.detections_skipped_by_reason[reason];
}

// Step 4, the observer's side: each detection stamped up to until_s
// composed with the odometry from its nearest vertex to its stamp. One whose
// nearest vertex is not processed yet waits for the next call.
void RobotFrontEnd::AddDetections(double until_s) {
  detection_done_.resize(robot_.detections.size(), false);
  for (std::size_t i = 0; i < robot_.detections.size(); ++i) {
    const RobotDetection& d = robot_.detections[i];
    if (detection_done_[i] || d.stamp_s > until_s) continue;
    const std::optional<int> nearest = NearestVertex(d.stamp_s);
    if (nearest && static_cast<std::size_t>(*nearest) >= processed_) continue;
    detection_done_[i] = true;
    const auto target = robot_ids_.find(d.target);
    if (target == robot_ids_.end() || target->second == robot_id_) {
      SkipDetection("unknown target");
      continue;
    }
    if (!Finite(d.T_observer_target) || !Information(d.covariance)) {
      SkipDetection("non-finite pose or indefinite covariance");
      continue;
    }
    const Vertex* v = nearest ? &vertices_[static_cast<std::size_t>(*nearest)] : nullptr;
    if (!v || std::abs(v->stamp_s - d.stamp_s) > options_.detection_max_offset_s) {
      SkipDetection("no own vertex near the stamp");
      continue;
    }
    auto T_vertex_observer = RelativePose(chooser_.odometry(), v->stamp_s, d.stamp_s, options_.odometry_max_gap_s);
    auto path = chooser_.PathAt(d.stamp_s);
    if (!T_vertex_observer.ok() || !path.ok()) {
      SkipDetection("outside the own recording");
      continue;
    }
    Sighting s;
    s.observer_keyframe = VertexKey(*nearest);
    s.target = target->second;
    s.stamp_s = d.stamp_s;
    s.T_keyframe_target = *T_vertex_observer * d.T_observer_target;
    s.covariance = ComposedCovariance(RelativeCovariance(v->path_m, *path), d.T_observer_target, d.covariance);
    sightings_.push_back(s);
    ++stats_.sightings;
  }
}

StatusOr<PoseConstraint> RobotFrontEnd::ResolveSighting(const Sighting& sighting) {
  const auto refuse = [&](const std::string& reason) {
    SkipDetection(reason);
    return InvalidArgument(fmt::format("sighting by {} at {:.6f} s: {}", KeyToString(sighting.observer_keyframe),
                                       sighting.stamp_s, reason));
  };
  if (sighting.target != robot_id_) return refuse(fmt::format("it names robot {}, not {}", sighting.target, robot_id_));
  const auto observer = KeyRobot(sighting.observer_keyframe);
  if (!observer || *observer == robot_id_) return refuse("its observer is not another robot");
  if (!std::isfinite(sighting.stamp_s) || !Finite(sighting.T_keyframe_target) ||
      std::abs(sighting.T_keyframe_target.rotation.norm() - 1.0) > 1e-3 || !Information(sighting.covariance)) {
    return refuse("non-finite pose or indefinite covariance");
  }
  if (!started_) return FailedPrecondition("the recording is not processed yet");
  if (live_open_ && !(sighting.stamp_s <= processed_until_s())) {
    return FailedPrecondition(fmt::format("the live data has not reached {:.6f} s yet", sighting.stamp_s));
  }
  const std::optional<int> nearest = NearestVertex(sighting.stamp_s);
  const Vertex* v = nearest ? &vertices_[static_cast<std::size_t>(*nearest)] : nullptr;
  if (!v || std::abs(v->stamp_s - sighting.stamp_s) > options_.detection_max_offset_s) {
    return refuse("no vertex of the target near the stamp");
  }
  if (static_cast<std::size_t>(*nearest) >= processed_) {
    return FailedPrecondition(fmt::format("vertex {} is not processed yet", KeyToString(VertexKey(*nearest))));
  }
  auto T_target_vertex = RelativePose(chooser_.odometry(), sighting.stamp_s, v->stamp_s, options_.odometry_max_gap_s);
  auto path = chooser_.PathAt(sighting.stamp_s);
  if (!T_target_vertex.ok() || !path.ok()) return refuse("outside the target's recording");
  const Matrix6d covariance =
      ComposedCovariance(sighting.covariance, *T_target_vertex, RelativeCovariance(*path, v->path_m));
  const std::optional<Matrix6d> information = Information(covariance);
  if (!information) return refuse("indefinite composed covariance");
  PoseConstraint c;
  c.from = sighting.observer_keyframe;
  c.to = VertexKey(*nearest);
  c.T_from_to = sighting.T_keyframe_target * *T_target_vertex;
  c.information = *information;
  c.kind = ConstraintKind::kSeparator;
  for (const PoseConstraint& known : subgraph_.separators) {
    if (known.from == c.from && known.to == c.to) return known;  // sent again (a restarted observer)
  }
  subgraph_.separators.push_back(c);
  ++stats_.detection_separators;
  return c;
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

void RobotFrontEnd::AddSubmap(int vertex) {
  auto submap = BuildSubmap(vertex);
  matching::StageTimings timings;
  auto features = submap.ok() ? matcher_->ExtractFeatures(*submap, &timings)
                              : StatusOr<matching::ScanFeatures>(submap.status());
  stats_.features_cpu_s += timings.total_ms() / 1e3;
  if (!features.ok()) {
    ++stats_.scans_rejected;
    return;
  }
  if (options_.loop_closures) TryLoopClosure(vertex, *features);
  const Vertex& v = vertices_[static_cast<std::size_t>(vertex)];
  const auto index = KeyIndex(VertexKey(vertex));
  if (!matcher_->AddKeyframe(index, v.stamp_s, v.T_odom_body, *features).ok()) {
    ++stats_.scans_rejected;
    return;
  }
  keyframes_.push_back({vertex, std::move(*features)});
  stats_.keyframes = static_cast<int>(keyframes_.size());
}

// Step 3, against own keyframes placed by dead reckoning, with the window at
// the new keyframe's dead-reckoning pose.
void RobotFrontEnd::TryLoopClosure(int vertex, const matching::ScanFeatures& features) {
  const Vertex& current = vertices_[static_cast<std::size_t>(vertex)];
  const auto old_enough = [&](const matching::KeyframeId& k) {
    if (static_cast<RobotId>(k.robot_id) != robot_id_) return false;
    const auto it = vertex_by_index_.find(k.keyframe_id);
    return it != vertex_by_index_.end() &&
           current.path_m - vertices_[static_cast<std::size_t>(it->second)].path_m >= options_.loop_min_path_m;
  };
  matching::StageTimings timings;
  const Pose3& T_current = current.T_odom_body;
  const matching::MatchConstraint m = matcher_->Match(features, T_current, &timings, old_enough);
  stats_.matching_cpu_s += timings.total_ms() / 1e3;
  ++stats_.match_terminations[matching::MatchTerminationName(m.termination)];
  if (!m.accepted() || !old_enough(m.matched_keyframe)) return;
  const int old_vertex = vertex_by_index_.at(m.matched_keyframe.keyframe_id);
  const double path = current.path_m - vertices_[static_cast<std::size_t>(old_vertex)].path_m;
  if (!WithinGate(m.T_keyframe_scan, vertices_[static_cast<std::size_t>(old_vertex)].T_odom_body.Inverse() * T_current,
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

Status RobotFrontEnd::Plan() {
  if (started_) return Status::Ok();
  CMAP_RETURN_IF_ERROR(SelectVertices());
  increments_.clear();
  for (std::size_t v = 0; v < vertices_.size(); ++v) increments_.push_back(WheelIncrement(v));
  next_submap_m_ = options_.submap_length_m;  // the first submap needs a full length
  started_ = true;
  return Status::Ok();
}

Status RobotFrontEnd::ProcessUntil(double until_s, const std::map<Key, Pose3>& estimate) {
  CMAP_RETURN_IF_ERROR(Plan());
  KeyframesToDeadReckoning();
  for (; processed_ < vertices_.size() && vertices_[processed_].stamp_s <= until_s; ++processed_) {
    const std::size_t v = processed_;
    if (options_.scan_odometry.enabled) ScanOdometryStep(v);
    CMAP_RETURN_IF_ERROR(AddVertex(v, estimate));
    if (vertices_[v].path_m >= next_submap_m_) {
      AddSubmap(static_cast<int>(v));
      next_submap_m_ = vertices_[v].path_m + options_.submap_spacing_m;
    }
  }
  // Live, a detection after the newest vertex may be nearer the next one.
  if (options_.detections) AddDetections(live_open_ ? std::min(until_s, processed_until_s()) : until_s);
  return Status::Ok();
}

Status RobotFrontEnd::AppendOdometry(const StampedPose& sample) { return chooser_.AppendOdometry(sample); }

bool RobotFrontEnd::WantsScan(double stamp_s) const {
  if (!robot_.scan_stamps.empty() && !(stamp_s > robot_.scan_stamps.back())) return false;
  VertexChoice c;
  const auto verdict = chooser_.Judge(stamp_s, &c);
  return verdict.ok() && *verdict == VertexChooser::Verdict::kChosen;
}

StatusOr<bool> RobotFrontEnd::AppendScan(const std::string& path, double stamp_s) {
  if (!std::isfinite(stamp_s) || (!robot_.scan_stamps.empty() && stamp_s <= robot_.scan_stamps.back())) {
    return InvalidArgument(fmt::format("scan {} at {:.6f} s is not after the last scan", path, stamp_s));
  }
  if (!(stamp_s <= chooser_.newest_odometry_stamp_s())) {
    return InvalidArgument(fmt::format("scan {} at {:.6f} s is past the newest odometry", path, stamp_s));
  }
  robot_.scan_paths.push_back(path);
  robot_.scan_stamps.push_back(stamp_s);
  return ConsiderScan(robot_.scan_stamps.size() - 1);
}

Status RobotFrontEnd::AppendDetection(const RobotDetection& detection) {
  if (detection.observer != robot_.name) {
    return InvalidArgument(fmt::format("a detection by '{}' is not robot '{}''s", detection.observer, robot_.name));
  }
  robot_.detections.push_back(detection);
  return Status::Ok();
}

Status RobotFrontEnd::SetSensorExtrinsic(const Pose3& T_body_sensor) {
  if (!scan_cache_.empty() || processed_ > 0) {
    return FailedPrecondition("the sensor extrinsic cannot change once scans are read");
  }
  if (!Finite(T_body_sensor)) return InvalidArgument("non-finite sensor extrinsic");
  robot_.sensor.T_body_sensor = T_body_sensor;
  return Status::Ok();
}

double RobotFrontEnd::newest_odometry_stamp_s() const {
  return chooser_.newest_odometry_stamp_s();
}

double RobotFrontEnd::processed_until_s() const {
  return processed_ == 0 ? -std::numeric_limits<double>::infinity() : vertices_[processed_ - 1].stamp_s;
}

std::optional<double> RobotFrontEnd::NextVertexStamp() const {
  if (processed_ >= vertices_.size()) return std::nullopt;
  return vertices_[processed_].stamp_s;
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

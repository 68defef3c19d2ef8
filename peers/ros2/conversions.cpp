#include "peers/ros2/conversions.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <cstring>
#include <optional>
#include <utility>

#include "peers/ros2/topics.h"

namespace cmap::peers::ros2 {
namespace {

namespace gm = geometry_msgs::msg;
namespace sm = sensor_msgs::msg;
namespace pf = sensor_msgs::msg::PointField_Constants;

// ---- point fields ----

// Bytes of one element of `datatype`, 0 for a value outside 1..8.
int DatatypeSize(std::uint8_t datatype) {
  switch (datatype) {
    case pf::INT8:
    case pf::UINT8:
      return 1;
    case pf::INT16:
    case pf::UINT16:
      return 2;
    case pf::INT32:
    case pf::UINT32:
    case pf::FLOAT32:
      return 4;
    case pf::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

const sm::PointField* FindField(const sm::PointCloud2& cloud, const std::string& name) {
  for (const sm::PointField& f : cloud.fields()) {
    if (f.name() == name) return &f;
  }
  return nullptr;
}

template <typename T>
T Load(const std::uint8_t* p) {
  T value;
  std::memcpy(&value, p, sizeof value);
  return value;
}

// One element of a field as a double (little-endian host and data).
double ReadNumber(const std::uint8_t* p, std::uint8_t datatype) {
  switch (datatype) {
    case pf::INT8:
      return Load<std::int8_t>(p);
    case pf::UINT8:
      return Load<std::uint8_t>(p);
    case pf::INT16:
      return Load<std::int16_t>(p);
    case pf::UINT16:
      return Load<std::uint16_t>(p);
    case pf::INT32:
      return Load<std::int32_t>(p);
    case pf::UINT32:
      return Load<std::uint32_t>(p);
    case pf::FLOAT32:
      return Load<float>(p);
    default:
      return Load<double>(p);
  }
}

// Where the fields CMAP reads sit in a point record; nullptr: absent.
struct CloudLayout {
  const sm::PointField* xyz[3] = {nullptr, nullptr, nullptr};
  const sm::PointField* rgb = nullptr;
  const sm::PointField* intensity = nullptr;
};

// ---- PointCloud2 checks, in the order a reader meets them ----

Status CheckCloudHeader(const sm::PointCloud2& cloud, const Ros2InputOptions& options) {
  const std::string& frame = cloud.header().frame_id();
  if (frame.empty() || (!options.cloud_frame.empty() && frame != options.cloud_frame)) {
    return InvalidArgument(
        fmt::format("unknown_frame: PointCloud2 in frame '{}', expected '{}'", frame,
                    options.cloud_frame.empty() ? "any non-empty" : options.cloud_frame));
  }
  const std::uint64_t points = std::uint64_t{cloud.width()} * cloud.height();
  if (points == 0) {
    return InvalidArgument(
        fmt::format("empty_cloud: {} x {} points", cloud.height(), cloud.width()));
  }
  if (points > static_cast<std::uint64_t>(options.max_points)) {
    return InvalidArgument(
        fmt::format("too_many_points: {} points, at most {}", points, options.max_points));
  }
  if (cloud.is_bigendian())
    return InvalidArgument("big_endian: big-endian point data is not decoded");
  return Status::Ok();
}

Status CheckFields(const sm::PointCloud2& cloud) {
  for (const sm::PointField& f : cloud.fields()) {
    const int size = DatatypeSize(f.datatype());
    if (size == 0) {
      return InvalidArgument(
          fmt::format("unknown_datatype: field '{}' has datatype {}", f.name(), f.datatype()));
    }
    const std::uint64_t end =
        std::uint64_t{f.offset()} + std::uint64_t(size) * std::max<std::uint32_t>(f.count(), 1);
    if (end > cloud.point_step()) {
      return InvalidArgument(
          fmt::format("field_outside_point: field '{}' ends at byte {}, point_step is {}", f.name(),
                      end, cloud.point_step()));
    }
  }
  return Status::Ok();
}

Status CheckDataLength(const sm::PointCloud2& cloud) {
  if (std::uint64_t{cloud.width()} * cloud.point_step() > cloud.row_step()) {
    return InvalidArgument(fmt::format("row_step_too_small: row_step {} < width {} x point_step {}",
                                       cloud.row_step(), cloud.width(), cloud.point_step()));
  }
  const std::uint64_t expected = std::uint64_t{cloud.row_step()} * cloud.height();
  if (cloud.data().size() != expected) {
    return InvalidArgument(
        fmt::format("data_length_mismatch: {} data bytes, row_step {} x height {} = {}",
                    cloud.data().size(), cloud.row_step(), cloud.height(), expected));
  }
  return Status::Ok();
}

StatusOr<CloudLayout> FindLayout(const sm::PointCloud2& cloud) {
  CloudLayout layout;
  const char* names[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    layout.xyz[i] = FindField(cloud, names[i]);
    if (!layout.xyz[i]) return InvalidArgument(fmt::format("missing_xyz: no field '{}'", names[i]));
    const std::uint8_t type = layout.xyz[i]->datatype();
    if (type != pf::FLOAT32 && type != pf::FLOAT64) {
      return InvalidArgument(
          fmt::format("xyz_not_float: field '{}' has datatype {}", names[i], type));
    }
  }
  layout.rgb = FindField(cloud, "rgb");
  if (!layout.rgb) layout.rgb = FindField(cloud, "rgba");
  if (layout.rgb && layout.rgb->datatype() != pf::FLOAT32 && layout.rgb->datatype() != pf::UINT32) {
    layout.rgb = nullptr;  // documented: colour only as packed 4 bytes
  }
  layout.intensity = FindField(cloud, "intensity");
  return layout;
}

// ---- decoding ----

// Appends the point at `p` when its coordinates are finite; false when it was left out.
bool AppendPoint(const std::uint8_t* p, const CloudLayout& layout, StampedCloud* out,
                 Eigen::Index n) {
  Eigen::Vector3f xyz;
  for (int i = 0; i < 3; ++i) {
    xyz[i] = static_cast<float>(ReadNumber(p + layout.xyz[i]->offset(), layout.xyz[i]->datatype()));
  }
  if (!xyz.allFinite()) return false;
  out->cloud_in_sensor.xyz.col(n) = xyz;
  if (layout.rgb) {
    const auto packed = Load<std::uint32_t>(p + layout.rgb->offset());
    out->cloud_in_sensor.rgb.col(n) << static_cast<std::uint8_t>((packed >> 16) & 0xff),
        static_cast<std::uint8_t>((packed >> 8) & 0xff), static_cast<std::uint8_t>(packed & 0xff);
  }
  if (layout.intensity) {
    out->intensity[n] = static_cast<float>(
        ReadNumber(p + layout.intensity->offset(), layout.intensity->datatype()));
  }
  return true;
}

StampedCloud DecodePoints(const sm::PointCloud2& cloud, const CloudLayout& layout) {
  const Eigen::Index capacity = Eigen::Index(cloud.width()) * cloud.height();
  StampedCloud out;
  out.frame_id = cloud.header().frame_id();
  out.cloud_in_sensor.xyz.resize(3, capacity);
  if (layout.rgb) out.cloud_in_sensor.rgb.resize(3, capacity);
  if (layout.intensity) out.intensity.resize(capacity);
  Eigen::Index n = 0;
  for (std::uint32_t row = 0; row < cloud.height(); ++row) {
    const std::uint8_t* p = cloud.data().data() + std::size_t(row) * cloud.row_step();
    for (std::uint32_t col = 0; col < cloud.width(); ++col, p += cloud.point_step()) {
      if (AppendPoint(p, layout, &out, n)) ++n;
    }
  }
  out.non_finite_dropped = capacity - n;
  out.cloud_in_sensor.xyz.conservativeResize(3, n);
  if (layout.rgb) out.cloud_in_sensor.rgb.conservativeResize(3, n);
  if (layout.intensity) out.intensity.resize(n);
  return out;
}

// ---- poses ----

gm::Quaternion ToRos2Quaternion(const Eigen::Quaterniond& q) {
  gm::Quaternion out;
  out.x(q.x());
  out.y(q.y());
  out.z(q.z());
  out.w(q.w());
  return out;
}

gm::Pose ToRos2Pose(const Pose3& T) {
  gm::Pose out;
  out.position().x(T.translation.x());
  out.position().y(T.translation.y());
  out.position().z(T.translation.z());
  out.orientation(ToRos2Quaternion(T.rotation));
  return out;
}

StatusOr<Pose3> FromRos2Pose(const gm::Pose& pose, double tolerance) {
  const Eigen::Vector3d t(pose.position().x(), pose.position().y(), pose.position().z());
  const gm::Quaternion& q = pose.orientation();
  const Eigen::Quaterniond rotation(q.w(), q.x(), q.y(), q.z());
  if (!t.allFinite() || !rotation.coeffs().allFinite()) {
    return InvalidArgument("non_finite_pose: a position or orientation value is not finite");
  }
  const double norm = rotation.norm();
  if (std::abs(norm - 1.0) > tolerance) {
    return InvalidArgument(
        fmt::format("non_unit_quaternion: norm {:.6g}, allowed 1 +- {:g}", norm, tolerance));
  }
  return Pose3(rotation.normalized(), t);
}

std_msgs::msg::Header MakeHeader(double stamp_s, const std::string& frame) {
  std_msgs::msg::Header header;
  header.stamp(ToRos2Time(stamp_s));
  header.frame_id(frame);
  return header;
}

sm::PointField MakeField(const char* name, std::uint32_t offset) {
  sm::PointField f;
  f.name(name);
  f.offset(offset);
  f.datatype(pf::FLOAT32);
  f.count(1);
  return f;
}

Status CheckFrame(const std::string& frame, const std::string& expected, const char* what) {
  if (!frame.empty() && (expected.empty() || frame == expected)) return Status::Ok();
  return InvalidArgument(fmt::format("unknown_frame: Odometry {} '{}', expected '{}'", what, frame,
                                     expected.empty() ? "any non-empty" : expected));
}

// ---- detections ----

Status CheckTargetFrame(const std::string& target, const std::string& observer) {
  if (target.empty() || !CheckRobotNamespace(target).ok()) {
    return InvalidArgument(fmt::format(
        "unknown_frame: detection frame_id '{}' does not name a robot (a ROS namespace)", target));
  }
  if (target == observer) {
    return InvalidArgument(
        fmt::format("unknown_frame: robot '{}' reports a detection of itself", observer));
  }
  return Status::Ok();
}

// The covariance as CMAP weighs it: finite, symmetric, positive definite; symmetrised so
// later inversions do not see rounding noise as asymmetry.
StatusOr<Matrix6d> FromRos2Covariance(const std::array<double, 36>& row_major) {
  const Matrix6d covariance =
      Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(row_major.data());
  if (!covariance.allFinite()) {
    return InvalidArgument("indefinite_covariance: a covariance value is not finite");
  }
  const double asymmetry = (covariance - covariance.transpose()).cwiseAbs().maxCoeff();
  const double scale = covariance.cwiseAbs().maxCoeff();
  if (asymmetry > 1e-9 * scale) {
    return InvalidArgument(
        fmt::format("indefinite_covariance: asymmetric by {:.3g} at a largest magnitude of {:.3g}",
                    asymmetry, scale));
  }
  const Matrix6d symmetric = 0.5 * (covariance + covariance.transpose());
  if (scale == 0.0 || symmetric.llt().info() != Eigen::Success) {
    return InvalidArgument(
        fmt::format("indefinite_covariance: not positive definite (smallest eigenvalue {:.3g})",
                    Eigen::SelfAdjointEigenSolver<Matrix6d>(symmetric).eigenvalues()(0)));
  }
  return symmetric;
}

Status CheckTransformFrames(const gm::TransformStamped& transform) {
  if (!transform.header().frame_id().empty() && !transform.child_frame_id().empty()) {
    return Status::Ok();
  }
  return InvalidArgument(fmt::format("unknown_frame: transform '{}' -> '{}' names an empty frame",
                                     transform.header().frame_id(), transform.child_frame_id()));
}

}  // namespace

builtin_interfaces::msg::Time ToRos2Time(double stamp_s) {
  double whole = std::floor(stamp_s);
  auto nanosec = static_cast<std::int64_t>(std::llround((stamp_s - whole) * 1e9));
  if (nanosec >= 1'000'000'000) {  // rounding up to the next second
    whole += 1.0;
    nanosec -= 1'000'000'000;
  }
  builtin_interfaces::msg::Time t;
  t.sec(static_cast<std::int32_t>(whole));
  t.nanosec(static_cast<std::uint32_t>(nanosec));
  return t;
}

StatusOr<double> FromRos2Time(const builtin_interfaces::msg::Time& stamp) {
  if (stamp.nanosec() >= 1'000'000'000u) {
    return InvalidArgument(
        fmt::format("invalid_stamp: nanosec {} is not below 1e9", stamp.nanosec()));
  }
  return double(stamp.sec()) + double(stamp.nanosec()) * 1e-9;
}

StatusOr<StampedCloud> FromRos2(const sm::PointCloud2& cloud, const Ros2InputOptions& options) {
  const StatusOr<double> stamp = FromRos2Time(cloud.header().stamp());
  if (!stamp.ok()) return stamp.status();
  CMAP_RETURN_IF_ERROR(CheckCloudHeader(cloud, options));
  CMAP_RETURN_IF_ERROR(CheckFields(cloud));
  CMAP_RETURN_IF_ERROR(CheckDataLength(cloud));
  const StatusOr<CloudLayout> layout = FindLayout(cloud);
  if (!layout.ok()) return layout.status();
  StampedCloud out = DecodePoints(cloud, *layout);
  if (out.cloud_in_sensor.xyz.cols() == 0) {
    return InvalidArgument(fmt::format(
        "no_finite_points: all {} points have a non-finite coordinate", out.non_finite_dropped));
  }
  out.stamp_s = *stamp;
  return out;
}

sm::PointCloud2 ToRos2(const StampedCloud& cloud) {
  const ScanCloud& scan = cloud.cloud_in_sensor;
  const bool has_intensity = !cloud.intensity.empty();
  sm::PointCloud2 out;
  out.header(MakeHeader(cloud.stamp_s, cloud.frame_id));
  out.fields().push_back(MakeField("x", 0));
  out.fields().push_back(MakeField("y", 4));
  out.fields().push_back(MakeField("z", 8));
  std::uint32_t step = 12;
  const std::uint32_t rgb_offset = step;
  if (scan.has_rgb()) out.fields().push_back(MakeField("rgb", std::exchange(step, step + 4)));
  const std::uint32_t intensity_offset = step;
  if (has_intensity) out.fields().push_back(MakeField("intensity", std::exchange(step, step + 4)));
  const auto n = static_cast<std::uint32_t>(scan.xyz.cols());
  out.height(1);
  out.width(n);
  out.is_bigendian(false);
  out.point_step(step);
  out.row_step(step * n);
  out.is_dense(scan.xyz.allFinite());
  out.data().resize(std::size_t(step) * n);
  for (std::uint32_t i = 0; i < n; ++i) {
    std::uint8_t* p = out.data().data() + std::size_t(i) * step;
    std::memcpy(p, scan.xyz.col(i).data(), 12);
    if (scan.has_rgb()) {
      const std::uint32_t packed = (std::uint32_t{scan.rgb(0, i)} << 16) |
                                   (std::uint32_t{scan.rgb(1, i)} << 8) | scan.rgb(2, i);
      std::memcpy(p + rgb_offset, &packed, 4);
    }
    if (has_intensity) std::memcpy(p + intensity_offset, &cloud.intensity[i], 4);
  }
  return out;
}

StatusOr<OdometrySample> FromRos2(const nav_msgs::msg::Odometry& odometry,
                                  const Ros2InputOptions& options) {
  const StatusOr<double> stamp = FromRos2Time(odometry.header().stamp());
  if (!stamp.ok()) return stamp.status();
  CMAP_RETURN_IF_ERROR(CheckFrame(odometry.header().frame_id(), options.odom_frame, "frame_id"));
  CMAP_RETURN_IF_ERROR(CheckFrame(odometry.child_frame_id(), options.body_frame, "child_frame_id"));
  const StatusOr<Pose3> pose =
      FromRos2Pose(odometry.pose().pose(), options.quaternion_norm_tolerance);
  if (!pose.ok()) return pose.status();
  return OdometrySample{*stamp, odometry.header().frame_id(), odometry.child_frame_id(), *pose};
}

nav_msgs::msg::Odometry ToRos2(const OdometrySample& odometry) {
  nav_msgs::msg::Odometry out;
  out.header(MakeHeader(odometry.stamp_s, odometry.odom_frame));
  out.child_frame_id(odometry.body_frame);
  out.pose().pose(ToRos2Pose(odometry.T_odom_body));
  return out;
}

StatusOr<DetectionSample> FromRos2(const gm::PoseWithCovarianceStamped& detection,
                                   const std::string& observer, const Ros2InputOptions& options) {
  const StatusOr<double> stamp = FromRos2Time(detection.header().stamp());
  if (!stamp.ok()) return stamp.status();
  CMAP_RETURN_IF_ERROR(CheckTargetFrame(detection.header().frame_id(), observer));
  const StatusOr<Pose3> pose =
      FromRos2Pose(detection.pose().pose(), options.quaternion_norm_tolerance);
  if (!pose.ok()) return pose.status();
  const StatusOr<Matrix6d> covariance = FromRos2Covariance(detection.pose().covariance());
  if (!covariance.ok()) return covariance.status();
  return DetectionSample{*stamp, observer, detection.header().frame_id(), *pose, *covariance};
}

gm::PoseWithCovarianceStamped ToRos2(const DetectionSample& detection) {
  gm::PoseWithCovarianceStamped out;
  out.header(MakeHeader(detection.stamp_s, detection.target));
  out.pose().pose(ToRos2Pose(detection.T_observer_target));
  Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(out.pose().covariance().data()) =
      detection.covariance;
  return out;
}

StatusOr<FrameTransform> FromRos2(const gm::TransformStamped& transform,
                                  const Ros2InputOptions& options) {
  const StatusOr<double> stamp = FromRos2Time(transform.header().stamp());
  if (!stamp.ok()) return stamp.status();
  CMAP_RETURN_IF_ERROR(CheckTransformFrames(transform));
  gm::Pose pose;  // the same checks as a pose's
  pose.position().x(transform.transform().translation().x());
  pose.position().y(transform.transform().translation().y());
  pose.position().z(transform.transform().translation().z());
  pose.orientation(transform.transform().rotation());
  const StatusOr<Pose3> T = FromRos2Pose(pose, options.quaternion_norm_tolerance);
  if (!T.ok()) return T.status();
  return FrameTransform{*stamp, transform.header().frame_id(), transform.child_frame_id(), *T};
}

nav_msgs::msg::Path ToRos2(const StampedPath& path) {
  nav_msgs::msg::Path out;
  out.header(MakeHeader(path.stamp_s, path.frame_id));
  out.poses().reserve(path.poses.size());
  for (const StampedPose& pose : path.poses) {
    gm::PoseStamped stamped;
    stamped.header(MakeHeader(pose.stamp_s, path.frame_id));
    stamped.pose(ToRos2Pose(pose.T_world_body));
    out.poses().push_back(std::move(stamped));
  }
  return out;
}

tf2_msgs::msg::TFMessage ToRos2(const std::vector<FrameTransform>& transforms) {
  tf2_msgs::msg::TFMessage out;
  for (const FrameTransform& t : transforms) {
    gm::TransformStamped stamped;
    stamped.header(MakeHeader(t.stamp_s, t.parent_frame));
    stamped.child_frame_id(t.child_frame);
    stamped.transform().translation().x(t.T_parent_child.translation.x());
    stamped.transform().translation().y(t.T_parent_child.translation.y());
    stamped.transform().translation().z(t.T_parent_child.translation.z());
    stamped.transform().rotation(ToRos2Quaternion(t.T_parent_child.rotation));
    out.transforms().push_back(std::move(stamped));
  }
  return out;
}

}  // namespace cmap::peers::ros2

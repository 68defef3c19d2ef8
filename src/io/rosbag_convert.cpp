#include "io/rosbag_convert.h"

#include <fmt/format.h>

#include <cmath>
#include <cstring>

namespace cmap::rosbag_import {
namespace {

const char* DatatypeName(uint8_t datatype) {
  using F = sensor_msgs::PointField;
  switch (datatype) {
    case F::INT8: return "int8";
    case F::UINT8: return "uint8";
    case F::INT16: return "int16";
    case F::UINT16: return "uint16";
    case F::INT32: return "int32";
    case F::UINT32: return "uint32";
    case F::FLOAT32: return "float32";
    case F::FLOAT64: return "float64";
    default: return "unknown";
  }
}

int DatatypeSize(uint8_t datatype) {
  using F = sensor_msgs::PointField;
  switch (datatype) {
    case F::INT8: case F::UINT8: return 1;
    case F::INT16: case F::UINT16: return 2;
    case F::INT32: case F::UINT32: case F::FLOAT32: return 4;
    case F::FLOAT64: return 8;
    default: return 0;
  }
}

std::string FieldList(const sensor_msgs::PointCloud2& cloud) {
  std::string out;
  for (const auto& f : cloud.fields) {
    out += fmt::format("{}{} {}", out.empty() ? "" : ", ", f.name, DatatypeName(f.datatype));
  }
  return out.empty() ? "none" : out;
}

const sensor_msgs::PointField* FindField(const sensor_msgs::PointCloud2& cloud, const char* name) {
  for (const auto& f : cloud.fields)
    if (f.name == name) return &f;
  return nullptr;
}

float ReadCoordinate(const uint8_t* p, bool is_double) {
  if (is_double) {
    double d;
    std::memcpy(&d, p, sizeof d);
    return static_cast<float>(d);
  }
  float f;
  std::memcpy(&f, p, sizeof f);
  return f;
}

// The cloud's declared geometry fits its data and every field fits its point record.
Status CheckCloudSize(const sensor_msgs::PointCloud2& cloud, const std::string& topic) {
  const uint64_t width = cloud.width, height = cloud.height;
  for (const auto& f : cloud.fields) {
    if (uint64_t{f.offset} + uint64_t(DatatypeSize(f.datatype)) * std::max<uint32_t>(f.count, 1) >
        cloud.point_step) {
      return InvalidArgument(fmt::format("topic '{}': PointCloud2 field '{}' does not fit in point_step {}",
                                         topic, f.name, cloud.point_step));
    }
  }
  const bool rows_fit = width * cloud.point_step <= cloud.row_step || height == 0 || width == 0;
  if (!rows_fit || cloud.data.size() < height * cloud.row_step) {
    return InvalidArgument(fmt::format(
        "topic '{}': PointCloud2 of {} x {} points (point_step {}, row_step {}) has {} data bytes",
        topic, height, width, cloud.point_step, cloud.row_step, cloud.data.size()));
  }
  return Status::Ok();
}

}  // namespace

StatusOr<CloudLayout> FindCloudLayout(const sensor_msgs::PointCloud2& cloud, const std::string& topic) {
  using F = sensor_msgs::PointField;
  if (cloud.is_bigendian) {
    return InvalidArgument(fmt::format("topic '{}': big-endian PointCloud2 is not supported", topic));
  }
  CloudLayout layout;
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    const F* f = FindField(cloud, axes[a]);
    if (f == nullptr || (f->datatype != F::FLOAT32 && f->datatype != F::FLOAT64)) {
      return InvalidArgument(fmt::format(
          "topic '{}': PointCloud2 needs float32 or float64 fields x, y and z; it has no usable '{}' "
          "(fields: {})", topic, axes[a], FieldList(cloud)));
    }
    layout.offset[a] = static_cast<int>(f->offset);
    layout.is_double[a] = f->datatype == F::FLOAT64;
  }
  const F* rgb = FindField(cloud, "rgb");
  if (rgb == nullptr) rgb = FindField(cloud, "rgba");
  if (rgb != nullptr && DatatypeSize(rgb->datatype) == 4 && rgb->datatype != F::INT32) {
    layout.rgb_offset = static_cast<int>(rgb->offset);
  }
  CMAP_RETURN_IF_ERROR(CheckCloudSize(cloud, topic));
  return layout;
}

ScanCloud DecodeCloud(const sensor_msgs::PointCloud2& cloud, const CloudLayout& layout,
                      int64_t* dropped) {
  const int64_t total = int64_t{cloud.width} * cloud.height;
  ScanCloud scan;
  scan.xyz.resize(3, total);
  if (layout.rgb_offset >= 0) scan.rgb.resize(3, total);
  int64_t n = 0;
  for (uint32_t row = 0; row < cloud.height; ++row) {
    const uint8_t* record = cloud.data.data() + uint64_t{row} * cloud.row_step;
    for (uint32_t col = 0; col < cloud.width; ++col, record += cloud.point_step) {
      const float x = ReadCoordinate(record + layout.offset[0], layout.is_double[0]);
      const float y = ReadCoordinate(record + layout.offset[1], layout.is_double[1]);
      const float z = ReadCoordinate(record + layout.offset[2], layout.is_double[2]);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) continue;
      scan.xyz.col(n) << x, y, z;
      if (layout.rgb_offset >= 0) {
        uint32_t packed;
        std::memcpy(&packed, record + layout.rgb_offset, sizeof packed);
        scan.rgb.col(n) << uint8_t(packed >> 16), uint8_t(packed >> 8), uint8_t(packed);
      }
      ++n;
    }
  }
  *dropped += total - n;
  // Shrinking keeps the leading columns in place (column-major storage).
  scan.xyz.conservativeResize(3, n);
  if (layout.rgb_offset >= 0) scan.rgb.conservativeResize(3, n);
  return scan;
}

StatusOr<Pose3> ToPose3(const geometry_msgs::Pose& pose, const std::string& what) {
  const Eigen::Quaterniond q(pose.orientation.w, pose.orientation.x, pose.orientation.y,
                             pose.orientation.z);
  const Eigen::Vector3d t(pose.position.x, pose.position.y, pose.position.z);
  if (!t.allFinite() || !q.coeffs().allFinite() || std::abs(q.norm() - 1.0) > 1e-3) {
    return InvalidArgument(fmt::format("{}: pose ({} {} {}, quaternion xyzw {} {} {} {}) is not finite "
                                       "with a unit quaternion", what, t.x(), t.y(), t.z(), q.x(), q.y(),
                                       q.z(), q.w()));
  }
  return Pose3(q.normalized(), t);
}

StatusOr<RobotDetection> ToDetection(const geometry_msgs::PoseWithCovarianceStamped& msg,
                                     const std::string& observer, const std::string& what) {
  RobotDetection d;
  d.stamp_s = msg.header.stamp.toSec();
  d.observer = observer;
  const std::string frame = FrameName(msg.header.frame_id);
  d.target = frame.substr(0, frame.find('/'));
  if (d.target.empty() || d.target == observer) {
    return InvalidArgument(fmt::format("{}: header.frame_id '{}' must name another robot", what,
                                       msg.header.frame_id));
  }
  auto pose = ToPose3(msg.pose.pose, what);
  if (!pose.ok()) return pose.status();
  d.T_observer_target = *pose;
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) d.covariance(r, c) = msg.pose.covariance[6 * r + c];
  if (!d.covariance.allFinite()) return InvalidArgument(what + ": covariance is not finite");
  d.covariance = 0.5 * (d.covariance + d.covariance.transpose()).eval();
  return d;
}

std::string FrameName(const std::string& frame) {
  return !frame.empty() && frame[0] == '/' ? frame.substr(1) : frame;
}

Status AddStaticTransforms(const tf2_msgs::TFMessage& msg, const std::string& topic,
                           StaticTransforms* transforms) {
  for (const auto& t : msg.transforms) {
    geometry_msgs::Pose pose;
    pose.position.x = t.transform.translation.x;
    pose.position.y = t.transform.translation.y;
    pose.position.z = t.transform.translation.z;
    pose.orientation = t.transform.rotation;
    const std::string child = FrameName(t.child_frame_id);
    auto T_parent_child = ToPose3(pose, fmt::format("topic '{}', transform to '{}'", topic, child));
    if (!T_parent_child.ok()) return T_parent_child.status();
    transforms->parent_of[child] = {FrameName(t.header.frame_id), *T_parent_child};
  }
  return Status::Ok();
}

std::optional<Pose3> ChainToBody(const StaticTransforms& transforms, const std::string& sensor_frame,
                                 std::string* body_frame) {
  Pose3 T_frame_sensor;  // `frame` walks up from the sensor
  std::string frame = sensor_frame;
  // A chain longer than the number of transforms has a cycle.
  for (std::size_t step = 0; step <= transforms.parent_of.size(); ++step) {
    if (!body_frame->empty() && frame == *body_frame) return T_frame_sensor;
    const auto it = transforms.parent_of.find(frame);
    if (it == transforms.parent_of.end()) {
      if (!body_frame->empty() || step == 0) return std::nullopt;
      *body_frame = frame;  // the root of the chain
      return T_frame_sensor;
    }
    T_frame_sensor = it->second.second * T_frame_sensor;
    frame = it->second.first;
  }
  return std::nullopt;
}

}  // namespace cmap::rosbag_import

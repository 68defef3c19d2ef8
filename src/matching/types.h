// Plain value types at the boundary of the submap-matching module.
//
// Nothing here mentions PCL: other modules (the peer, the DDS conversion, the
// simulation) exchange clouds, features and landmark summaries with matching
// through these types only, so they never compile PCL. All coordinates are
// metres; the frame of every point is named by the field or the owning type.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "geometry/pose3.h"

namespace cmap::matching {

struct Rgb {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
};

// A raw scan as a sensor or a file delivers it. Points may be non-finite
// (organised depth images); the filter stage drops them.
struct PointCloud {
  std::vector<Eigen::Vector3f> points;  // metres, in the cloud's own frame (e.g. sensor)
  std::vector<Rgb> colors;              // empty for XYZ clouds, else one per point
  // Where the sensor was, in the same frame: range filtering is relative to
  // it and normals are oriented towards it.
  Eigen::Vector3f sensor_origin = Eigen::Vector3f::Zero();

  bool has_color() const { return !colors.empty(); }
  std::size_t size() const { return points.size(); }
};

// The filtered, voxel-downsampled cloud with unit normals: what keypoints,
// descriptors and ICP work on. normals.size() == points.size(); colors is
// empty or of the same size. Points without a valid normal are removed.
struct SurfaceCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  std::vector<Rgb> colors;

  bool has_color() const { return !colors.empty(); }
  std::size_t size() const { return points.size(); }
};

// Descriptor families. Values are part of the wire format of LandmarkSummary.
enum class DescriptorKind : std::uint8_t {
  kFpfh33 = 1,         // FPFH (Rusu 2009), XYZ clouds
  kShotColor1344 = 2,  // colour SHOT / CSHOT (Tombari 2011), XYZRGB clouds
};
const char* DescriptorKindName(DescriptorKind kind);
// 33 or 1344; 0 for a value outside the enum (data from another robot).
int DescriptorDimension(DescriptorKind kind);

// Keypoints and their descriptors in one cloud's frame. Descriptors are
// stored row-major, one row of DescriptorDimension(kind) floats per keypoint,
// each row scaled to unit L2 norm so that descriptor-distance thresholds mean
// the same for both kinds (distances lie in [0, 2]).
struct FeatureSet {
  DescriptorKind kind = DescriptorKind::kFpfh33;
  std::vector<Eigen::Vector3f> keypoints;
  std::vector<float> descriptors;

  int dimension() const { return DescriptorDimension(kind); }
  std::size_t size() const { return keypoints.size(); }
  const float* descriptor(std::size_t i) const {
    return descriptors.data() + i * static_cast<std::size_t>(dimension());
  }
};

// Everything one scan contributes to matching, in the scan's frame.
struct ScanFeatures {
  SurfaceCloud surface;
  FeatureSet features;
};

// A keyframe's landmarks as one robot publishes them to the others: keypoints
// and descriptors, never the raw cloud. A plain value type with no PCL or DDS
// types so that peers/ can convert it to and from its IDL type in one place.
struct LandmarkSummary {
  std::uint32_t robot_id = 0;
  std::uint64_t keyframe_id = 0;
  double stamp_s = 0.0;
  Pose3 T_enu_keyframe;              // the sender's current estimate
  std::vector<float> keypoints_xyz;  // 3 floats per keypoint, metres, keyframe frame
  DescriptorKind descriptor_kind = DescriptorKind::kFpfh33;
  std::vector<float> descriptors;  // DescriptorDimension(kind) floats per keypoint

  std::size_t num_keypoints() const { return keypoints_xyz.size() / 3; }
  // Bytes of keypoint and descriptor payload, for logging the summary size.
  std::size_t payload_bytes() const {
    return (keypoints_xyz.size() + descriptors.size()) * sizeof(float);
  }
};

// OK when the summary is internally consistent: a known descriptor kind,
// keypoints_xyz a multiple of 3, descriptors exactly num_keypoints * dimension,
// every number finite and a valid pose. A summary from another robot is data:
// callers validate it before use and drop it on error.
Status ValidateSummary(const LandmarkSummary& summary);

// Packs features (in the keyframe frame) into a summary.
LandmarkSummary MakeLandmarkSummary(std::uint32_t robot_id, std::uint64_t keyframe_id,
                                    double stamp_s, const Pose3& T_enu_keyframe,
                                    const FeatureSet& features);

}  // namespace cmap::matching

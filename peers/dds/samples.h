// Plain values for the mapping topics that no other module defines yet:
// separator constraints as shared between robots, and map chunks. The
// consensus messages are consensus/messages.h and landmark summaries are
// matching::LandmarkSummary; nothing here mentions DDS.
#pragma once

#include <cstdint>
#include <vector>

#include "geometry/pose3.h"
#include "graph/key.h"
#include "graph/pose_graph.h"

namespace cmap::peers {

// Where a separator came from. Values are part of the wire format.
enum class SeparatorOrigin : std::uint8_t {
  kMatching = 1,   // landmark matching + ICP between two robots' keyframes
  kDetection = 2,  // one robot observed another directly
  kGiven = 3,      // came with the data (a multi-robot g2o folder)
};
const char* SeparatorOriginName(SeparatorOrigin origin);

// One separator as a robot publishes it. constraint.kind is kSeparator and
// its two keys belong to different robots.
struct SeparatorSample {
  PoseConstraint constraint;
  RobotId publisher = 0;
  SeparatorOrigin origin = SeparatorOrigin::kGiven;
  float score = 1.0f;
};

// A voxel-downsampled piece of one robot's map for the global map.
struct MapChunk {
  RobotId robot = 0;
  std::uint32_t chunk = 0;
  double stamp_s = 0.0;
  Pose3 T_enu_chunk;
  float voxel_size_m = 0.0f;
  std::vector<float> points_xyz;  // 3 floats per point, metres, chunk frame
};

}  // namespace cmap::peers

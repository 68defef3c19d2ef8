// Plain values for the mapping topics that no other module defines yet:
// separator constraints as shared between robots, and map trajectories. The
// consensus messages are consensus/messages.h and landmark summaries are
// matching::LandmarkSummary, map chunks map::MapChunk; nothing here mentions DDS.
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "geometry/pose3.h"
#include "graph/key.h"
#include "graph/pose_graph.h"
#include "outliers/separator_filter.h"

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

// Map chunks are map::MapChunk (map/map_chunk.h).

// A robot's newest keyframe poses for the team map (idl::MapTrajectory).
struct MapTrajectory {
  RobotId robot = 0;
  std::uint32_t incarnation = 1;
  std::uint32_t round = 0;
  std::uint32_t publication = 0;     // +1 per publication within an incarnation
  std::uint32_t num_separators = 0;  // > 0: the poses are in the team's frame
  std::map<Key, Pose3> T_team_keyframe;  // every key is the robot's
  // The recording's stamps of the keys that have one (a g2o team's have
  // none). The wire carries them only when every key has one.
  std::map<Key, double> stamp_s;

  // True when this publication replaces `other` of the same robot: a newer
  // incarnation, or the same one with a higher publication number.
  bool NewerThan(const MapTrajectory& other) const {
    return incarnation != other.incarnation ? incarnation > other.incarnation
                                            : publication > other.publication;
  }
};

// A robot's odometry chain for the consistency test of its separators
// (idl::OdometryChain).
struct OdometryChainSample {
  outliers::TrajectoryChain chain;
  std::uint32_t incarnation = 1;
  std::uint32_t publication = 0;  // +1 per publication within an incarnation

  bool NewerThan(const OdometryChainSample& other) const {
    return incarnation != other.incarnation ? incarnation > other.incarnation
                                            : publication > other.publication;
  }
};

}  // namespace cmap::peers

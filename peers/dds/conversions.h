// The one place where DDS-generated types (idl/*.idl) meet CMAP's plain
// types. Internal to peers/dds: nothing outside peers/ includes this file.
//
// To-wire conversions cannot fail: the plain types are valid by
// construction. From-wire conversions validate every field before anything
// is built, because a sample is data from another robot (or from a broken or
// hostile process on the domain): sizes of the flat sequences, finite
// numbers, unit quaternions, symmetric positive-definite information
// (graph/information.h), robots this peer knows, keys that belong to the
// sender, phases and enum values in range. A failure is INVALID_ARGUMENT
// whose message says what is wrong; the caller counts and drops the sample.
#pragma once

#include <cstdint>
#include <set>

#include "Consensus.h"
#include "Mapping.h"
#include "common/status.h"
#include "consensus/messages.h"
#include "map/map_chunk.h"
#include "mapping/sighting.h"
#include "matching/types.h"
#include "peers/dds/samples.h"

namespace cmap::peers {

// What a received sample is checked against.
struct ValidationContext {
  RobotId self = 0;
  // The team. Empty: any robot a key can encode (0 .. kMaxRobots-1).
  std::set<RobotId> known_robots;
  // What a map chunk may be (oversized, too far, ...) and how many keys a
  // map trajectory may carry, so a hostile sample costs bounded memory.
  map::MapChunkLimits chunk_limits;
  // 131072 keyframes: a day and a half at one a second; a trajectory at the
  // bound is an 8 MB sample.
  int max_trajectory_keys = 1 << 17;
  // Keypoints a landmark summary may carry (a keyframe's submap has a few
  // thousand; the front end caps them well below this).
  int max_summary_keypoints = 50000;

  bool IsKnown(RobotId robot) const;
};

// Plain -> wire. `destination` is a robot id or idl::kBroadcast.
idl::RotationEstimates ToIdl(const consensus::RotationEstimates& m, std::uint16_t destination);
idl::PoseUpdates ToIdl(const consensus::PoseUpdates& m, std::uint16_t destination);
idl::PoseEstimates ToIdl(const consensus::PoseEstimates& m, std::uint16_t destination);
idl::PeerStatus ToIdl(const consensus::PeerStatus& m, std::uint16_t destination);
idl::CoarseContributions ToIdl(const consensus::CoarseContribution& m, std::uint16_t destination);
idl::SeparatorConstraint ToIdl(const SeparatorSample& s);
idl::LandmarkSummary ToIdl(const matching::LandmarkSummary& s);
idl::MapChunk ToIdl(const map::MapChunk& c);
idl::MapTrajectory ToIdl(const MapTrajectory& t);
idl::OdometryChain ToIdl(const OdometryChainSample& c);

// Wire -> plain, validated. The sender of a consensus message must be a
// known robot other than `context.self`, and every key it carries must be
// one of the sender's own vertices (estimates are of the sender's poses).
StatusOr<consensus::RotationEstimates> FromIdl(const idl::RotationEstimates& m,
                                               const ValidationContext& context);
StatusOr<consensus::PoseUpdates> FromIdl(const idl::PoseUpdates& m,
                                         const ValidationContext& context);
StatusOr<consensus::PoseEstimates> FromIdl(const idl::PoseEstimates& m,
                                           const ValidationContext& context);
StatusOr<consensus::PeerStatus> FromIdl(const idl::PeerStatus& m,
                                        const ValidationContext& context);
// Sequence sizes (36 values a block, 6 a gradient entry), finite values,
// variables of known robots, pinned ones the sender's, row <= col, every
// off-diagonal block involving one of the sender's variables, no block or
// gradient variable twice, phase refine and a sweep >= 1.
StatusOr<consensus::CoarseContribution> FromIdl(const idl::CoarseContributions& m,
                                                const ValidationContext& context);
// Both robots known and different, the publisher one of them, a valid
// pose, positive-definite information, a known origin, a finite score.
StatusOr<SeparatorSample> FromIdl(const idl::SeparatorConstraint& s,
                                  const ValidationContext& context);
idl::Sighting ToIdl(const mapping::Sighting& s);
// Observer and target known and different, an index that fits a key, a
// finite stamp, a valid pose and a positive-definite covariance.
StatusOr<mapping::Sighting> FromIdl(const idl::Sighting& s, const ValidationContext& context);
// A known robot, a finite stamp, a valid pose, and matching::ValidateSummary.
StatusOr<matching::LandmarkSummary> FromIdl(const idl::LandmarkSummary& s,
                                            const ValidationContext& context);
// Map topics. Every error message starts with the reason's name, so the
// rejection log counts them by reason: unknown_robot, robot_key_mismatch
// (a keyframe or key of another robot), non_finite_stamp, truncated (a
// sequence that is not 3 values a point or 7 a key), too_many_points
// (oversized: more than context.chunk_limits.max_points, checked before
// anything is copied), rgb_size_mismatch, then map::ValidateMapChunk's
// (empty, non_finite_point, point_too_far, voxel_size_out_of_range).
StatusOr<map::MapChunk> FromIdl(const idl::MapChunk& c, const ValidationContext& context);
// unknown_robot, invalid_header (incarnation 0), truncated, too_many_keys,
// robot_key_mismatch, invalid_pose (non-finite or a quaternion further than
// 1e-6 from unit norm; accepted ones are normalised), duplicate_key.
StatusOr<MapTrajectory> FromIdl(const idl::MapTrajectory& t, const ValidationContext& context);
// Checked as outliers::BuildChain checks a chain, and bounded by
// max_trajectory_keys.
StatusOr<OdometryChainSample> FromIdl(const idl::OdometryChain& c, const ValidationContext& context);

// The serialised size of a sample (CDR payload plus the 4-byte
// encapsulation), the bytes it takes on the wire before RTPS headers.
template <typename IdlType>
std::size_t SerializedBytes(const IdlType& sample) {
  return IdlType::getCdrSerializedSize(sample) + 4;
}

}  // namespace cmap::peers

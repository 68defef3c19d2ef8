// A misbehaving robot floods the mapping topics with valid samples: a
// participant named after robot 2 (as a robot 2 gone wrong would be)
// publishes thousands of landmark summaries, map chunks, separators and
// sightings of keyframes nobody has, and one sample over each size bound
// (a chunk, a summary, a map trajectory, an odometry chain). Three
// cmap-peer processes (blocks world) must stay under a stated peak memory,
// say in status.json that robot 2 hit its caps and which oversized samples
// they refused, and still reach the centralised optimum: a separator to a
// vertex robot 2 never had must not reach the graph.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "MappingPubSubTypes.h"
#include "peer_team.h"
#include "peers/dds/conversions.h"
#include "raw_participant.h"

namespace cmap::peers {
namespace {

using testing::PeerTeam;
using testing::WaitFor;

constexpr int kDomain = 197;
constexpr int kFloodInstances = 4000;  // per topic
constexpr int kCap = 300;              // dds.max_instances_per_neighbour of the peers
// Peak resident memory a blocks-world peer may reach under the flood, and
// for each oversized sample twice its size: Fast DDS holds it as received
// and decoded before the size check can refuse it. The flood itself is
// 4000 * (17 + 30) kB = 190 MB: held, as a peer without a front end held
// the summaries it never took, it alone exceeds the bound.
constexpr double kPeakMemoryBoundMb = 150.0;

matching::LandmarkSummary Summary(int i) {
  matching::LandmarkSummary s;
  s.robot_id = 2;
  s.keyframe_id = MakeKey(2, 100000 + i);
  s.stamp_s = i;
  s.descriptor_kind = matching::DescriptorKind::kFpfh33;
  const int keypoints = 120;
  s.keypoints_xyz.assign(3 * keypoints, 1.0f);
  s.descriptors.assign(33 * keypoints, 0.5f);
  return s;
}

map::MapChunk Chunk(int i) {
  map::MapChunk c;
  c.robot = 2;
  c.keyframe = MakeKey(2, 100000 + i);
  c.stamp_s = i;
  c.voxel_size_m = 0.2;
  c.points_in_keyframe = Eigen::Matrix3Xf::Constant(3, 2500, 1.5f);
  return c;
}

// A separator from a keyframe robot 2 never had to one of robot 0's.
SeparatorSample PhantomSeparator(int i) {
  SeparatorSample s;
  s.constraint.from = MakeKey(2, 100000 + i);
  s.constraint.to = MakeKey(0, i % 10);
  s.constraint.T_from_to = Pose3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(i % 7, 1.0, 0.0));
  s.constraint.information = Matrix6d::Identity();
  s.constraint.kind = ConstraintKind::kSeparator;
  s.publisher = 2;
  s.origin = SeparatorOrigin::kMatching;
  return s;
}

mapping::Sighting PhantomSighting(int i) {
  mapping::Sighting s;
  s.observer_keyframe = MakeKey(2, 100000 + i);
  s.target = i % 2;
  s.stamp_s = i;
  s.T_keyframe_target = Pose3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(2.0, 0.0, 0.0));
  s.covariance = 0.01 * Matrix6d::Identity();
  return s;
}

// One sample past each size bound of ValidationContext, written once;
// these return their payload bytes. Keyframe samples (a chunk, a summary)
// go first, before the flood fills the instance caps.
double WriteOversizedKeyframeSamples(testing::RawParticipant* flooder) {
  const ValidationContext limits;
  map::MapChunk chunk = Chunk(kFloodInstances);
  chunk.points_in_keyframe = Eigen::Matrix3Xf::Constant(3, limits.chunk_limits.max_points + 1, 1.5f);
  EXPECT_TRUE((flooder->Write<idl::MapChunkPubSubType>(MapChunksQos(), ToIdl(chunk))));
  matching::LandmarkSummary summary = Summary(kFloodInstances);
  summary.keypoints_xyz.assign(3 * (limits.max_summary_keypoints + 1), 1.0f);
  summary.descriptors.assign(33 * (limits.max_summary_keypoints + 1), 0.5f);
  EXPECT_TRUE((flooder->Write<idl::LandmarkSummaryPubSubType>(LandmarksQos(), ToIdl(summary))));
  return 4.0 * (3.0 * chunk.points_in_keyframe.cols() + summary.keypoints_xyz.size() + summary.descriptors.size());
}

// A trajectory and an odometry chain are one instance per robot, the same
// instance as robot 2's own: written before its real chain was taken, the
// oversized one replaces it in the readers' keep-last history, and robot 2's
// separators then wait for a chain that never comes. So they go after the
// team converged (what a robot gone wrong does to its own chain is below
// what this test defends).
double WriteOversizedRobotSamples(testing::RawParticipant* flooder) {
  const ValidationContext limits;
  MapTrajectory trajectory;
  trajectory.robot = 2;
  trajectory.incarnation = 99;
  for (int i = 0; i <= limits.max_trajectory_keys; ++i) trajectory.T_team_keyframe[MakeKey(2, i)] = Pose3();
  EXPECT_TRUE((flooder->Write<idl::MapTrajectoryPubSubType>(MapTrajectoriesQos(), ToIdl(trajectory))));
  idl::OdometryChain chain;
  chain.robot(2);
  chain.incarnation(99);
  chain.keys().assign(limits.max_trajectory_keys + 1, MakeKey(2, 0));
  EXPECT_TRUE((flooder->Write<idl::OdometryChainPubSubType>(OdometryChainsQos(), chain)));
  return 64.0 * trajectory.T_team_keyframe.size() + 8.0 * chain.keys().size();
}

// VmHWM of process `pid`, in MB; 0 when unreadable.
double PeakMemoryMb(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  double kb = 0.0;
  while (in >> key) {
    if (key == "VmHWM:") {
      in >> kb;
      return kb / 1024.0;
    }
  }
  return 0.0;
}

TEST(Flood, AFloodingRobotIsCappedAndTheTeamStillConverges) {
  const TeamData data = testing::SplitBlocks("flood_data", 3);
  PeerTeam team("flood", kDomain, data, "", fmt::format(", max_instances_per_neighbour: {}", kCap));
  team.StartAll();
  DdsOptions options;
  options.domain_id = kDomain;
  options.loopback_only = true;
  testing::RawParticipant flooder(2, options);
  const TopicQos landmarks = LandmarksQos(), chunks = MapChunksQos();
  const TopicQos separators = SeparatorsQos(), sightings = SightingsQos();
  double oversized_bytes = WriteOversizedKeyframeSamples(&flooder);
  for (int i = 0; i < kFloodInstances; ++i) {
    ASSERT_TRUE((flooder.Write<idl::LandmarkSummaryPubSubType>(landmarks, ToIdl(Summary(i)))));
    ASSERT_TRUE((flooder.Write<idl::MapChunkPubSubType>(chunks, ToIdl(Chunk(i)))));
    ASSERT_TRUE((flooder.Write<idl::SeparatorConstraintPubSubType>(separators, ToIdl(PhantomSeparator(i)))));
    ASSERT_TRUE((flooder.Write<idl::SightingPubSubType>(sightings, ToIdl(PhantomSighting(i)))));
  }
  ASSERT_TRUE(WaitFor([&] { return team.Converged({0, 1, 2}); }, 60.0))
      << team.Status(0).dump() << "\n" << team.Status(1).dump();
  oversized_bytes += WriteOversizedRobotSamples(&flooder);
  const double oversized_mb = oversized_bytes / (1024.0 * 1024.0);
  for (RobotId r : {0, 1}) {
    // Durable samples reach late readers: let the flood's history arrive.
    EXPECT_TRUE(WaitFor([&] {
      const auto j = team.Status(r);
      if (j.is_null()) return false;
      for (const char* topic : {"landmarks", "map_chunks", "separators", "sightings"}) {
        if (j["caps_hit"].value(fmt::format("cmap/{}/robot2", topic), 0) == 0) return false;
      }
      for (const char* topic : {"map_trajectories", "odometry_chains"}) {  // written last
        if (j["rejections_by_reason"].value(fmt::format("cmap/{}/too_many_keys", topic), 0) == 0) return false;
      }
      return true;
    }, 30.0)) << "robot " << r << ": " << team.Status(r).dump();
    const auto rejections = team.Status(r)["rejections_by_reason"];
    for (const char* reason : {"cmap/map_chunks/too_many_points", "cmap/landmarks/too_many_keypoints",
                               "cmap/map_trajectories/too_many_keys", "cmap/odometry_chains/too_many_keys"}) {
      EXPECT_EQ(rejections.value(reason, 0), 1) << "robot " << r << ": " << reason << " in " << rejections.dump();
    }
    const double peak_mb = PeakMemoryMb(team.Process(r).pid());
    EXPECT_GT(peak_mb, 0.0);
    EXPECT_LT(peak_mb, kPeakMemoryBoundMb + 2.0 * oversized_mb) << "robot " << r;
    RecordProperty(fmt::format("robot{}_peak_mb", r), std::to_string(peak_mb));
  }
  for (RobotId r : {0, 1, 2}) EXPECT_EQ(team.Stop(r), 0) << "robot " << r;
  const SwarmResult result = team.Evaluate();
  ASSERT_TRUE(result.message.empty()) << result.message;
  EXPECT_LE(result.relative_gap, 1e-4);
}

}  // namespace
}  // namespace cmap::peers

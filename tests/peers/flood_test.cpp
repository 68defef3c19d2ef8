// A misbehaving robot floods the mapping topics with valid samples: a
// participant named after robot 2 (as a robot 2 gone wrong would be)
// publishes thousands of landmark summaries and map chunks of keyframes
// nobody has. Three cmap-peer processes (blocks world) must stay under a
// stated peak memory, say in status.json that robot 2 hit its caps, and
// still reach the centralised optimum.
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
// Peak resident memory a blocks-world peer may reach under the flood. The
// flood itself is 4000 * (17 + 30) kB = 190 MB: held, as a peer without a
// front end held the summaries it never took, it alone exceeds this.
// Measured: about 110 MB with the caps; 140 MB with caps too large to be
// hit (samples are taken and freed either way), which caps_hit catches.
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
  for (int i = 0; i < kFloodInstances; ++i) {
    ASSERT_TRUE((flooder.Write<idl::LandmarkSummaryPubSubType>(landmarks, ToIdl(Summary(i)))));
    ASSERT_TRUE((flooder.Write<idl::MapChunkPubSubType>(chunks, ToIdl(Chunk(i)))));
  }
  ASSERT_TRUE(WaitFor([&] { return team.Converged({0, 1, 2}); }, 60.0))
      << team.Status(0).dump() << "\n" << team.Status(1).dump();
  for (RobotId r : {0, 1}) {
    // Durable samples reach late readers: let the flood's history arrive.
    EXPECT_TRUE(WaitFor([&] {
      const auto j = team.Status(r);
      return !j.is_null() && j["caps_hit"].value("cmap/landmarks/robot2", 0) > 0 &&
             j["caps_hit"].value("cmap/map_chunks/robot2", 0) > 0;
    }, 30.0)) << "robot " << r << ": " << team.Status(r).dump();
    const double peak_mb = PeakMemoryMb(team.Process(r).pid());
    EXPECT_GT(peak_mb, 0.0);
    EXPECT_LT(peak_mb, kPeakMemoryBoundMb) << "robot " << r;
    RecordProperty(fmt::format("robot{}_peak_mb", r), std::to_string(peak_mb));
  }
  for (RobotId r : {0, 1, 2}) EXPECT_EQ(team.Stop(r), 0) << "robot " << r;
  const SwarmResult result = team.Evaluate();
  ASSERT_TRUE(result.message.empty()) << result.message;
  EXPECT_LE(result.relative_gap, 1e-4);
}

}  // namespace
}  // namespace cmap::peers

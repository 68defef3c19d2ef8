// The team map's two topics (issue 13): map chunks and map trajectories
// round trip plain -> IDL -> plain on random samples, and each kind of
// malformed sample is refused with an error that names its reason first,
// which the rejection log counts by that name. No DDS entities.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "peers/dds/conversions.h"
#include "peers/dds/rejection_log.h"

namespace cmap::peers {
namespace {

using ::testing::StartsWith;

constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();

ValidationContext Context() {
  ValidationContext c;
  c.self = 0;
  c.known_robots = {0, 1, 2};
  c.chunk_limits.max_points = 1000;
  c.max_trajectory_keys = 100;
  return c;
}

map::MapChunk RandomChunk(std::mt19937& rng, RobotId robot, int index, int points, bool rgb) {
  std::uniform_real_distribution<float> u(-20.0f, 20.0f);
  map::MapChunk c;
  c.robot = robot;
  c.keyframe = MakeKey(robot, index);
  c.stamp_s = 0.5 * index;
  c.voxel_size_m = 0.15;
  c.points_in_keyframe.resize(3, points);
  for (int i = 0; i < points; ++i) c.points_in_keyframe.col(i) << u(rng), u(rng), u(rng) * 0.1f;
  if (rgb) {
    c.rgb.resize(3, points);
    for (int i = 0; i < 3 * points; ++i) c.rgb.data()[i] = static_cast<std::uint8_t>(rng() % 256);
  }
  return c;
}

MapTrajectory RandomTrajectory(std::mt19937& rng, RobotId robot, int keys) {
  std::normal_distribution<double> n(0.0, 1.0);
  MapTrajectory t;
  t.robot = robot;
  t.incarnation = 2;
  t.round = 3;
  t.publication = 4;
  t.num_separators = 5;
  for (int i = 0; i < keys; ++i) {
    Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
    q.normalize();
    t.T_team_keyframe[MakeKey(robot, i)] = Pose3(q, Eigen::Vector3d(n(rng), n(rng), n(rng)) * 30.0);
    t.stamp_s[MakeKey(robot, i)] = 1.7e9 + 0.5 * i;
  }
  return t;
}

TEST(MapConversions, ChunksRoundTripBitExactWithAndWithoutColour) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const map::MapChunk c = RandomChunk(rng, 1 + trial % 2, trial, 1 + trial * 37, trial % 2 == 0);
    auto out = FromIdl(ToIdl(c), Context());
    ASSERT_TRUE(out.ok()) << out.status().ToString();
    EXPECT_EQ(out->robot, c.robot);
    EXPECT_EQ(out->keyframe, c.keyframe);
    EXPECT_EQ(out->stamp_s, c.stamp_s);
    EXPECT_EQ(out->voxel_size_m, c.voxel_size_m);
    EXPECT_EQ(out->points_in_keyframe, c.points_in_keyframe);
    EXPECT_EQ(out->rgb, c.rgb);
    EXPECT_EQ(out->has_rgb(), c.has_rgb());
  }
}

TEST(MapConversions, TrajectoriesRoundTrip) {
  std::mt19937 rng(8);
  const MapTrajectory t = RandomTrajectory(rng, 2, 50);
  auto out = FromIdl(ToIdl(t), Context());
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->robot, 2);
  EXPECT_EQ(out->incarnation, 2u);
  EXPECT_EQ(out->round, 3u);
  EXPECT_EQ(out->publication, 4u);
  EXPECT_EQ(out->num_separators, 5u);
  ASSERT_EQ(out->T_team_keyframe.size(), t.T_team_keyframe.size());
  for (const auto& [key, pose] : t.T_team_keyframe) {
    const Pose3& got = out->T_team_keyframe.at(key);
    EXPECT_LT((got.translation - pose.translation).norm(), 1e-12);
    EXPECT_LT(got.rotation.angularDistance(pose.rotation), 1e-9);
  }
  EXPECT_EQ(out->stamp_s, t.stamp_s);
  MapTrajectory unstamped = t;
  unstamped.stamp_s.erase(unstamped.stamp_s.begin());  // one key without: none sent
  EXPECT_TRUE(ToIdl(unstamped).stamps_s().empty());
  auto without = FromIdl(ToIdl(unstamped), Context());
  ASSERT_TRUE(without.ok()) << without.status().ToString();
  EXPECT_TRUE(without->stamp_s.empty());
}

// Every malformed chunk: refused, and its reason is the first word of the
// error, which RejectionLog counts under "<topic>/<reason>".
TEST(MapConversions, EachMalformedChunkIsRefusedWithItsNamedReason) {
  std::mt19937 rng(9);
  const idl::MapChunk good = ToIdl(RandomChunk(rng, 1, 4, 10, true));
  struct Case {
    const char* reason;
    std::function<void(idl::MapChunk&)> spoil;
  };
  const std::vector<Case> cases = {
      {"unknown_robot", [](idl::MapChunk& c) { c.robot(7); c.keyframe(MakeKey(7, 4)); }},
      {"robot_key_mismatch", [](idl::MapChunk& c) { c.keyframe(MakeKey(2, 4)); }},
      {"non_finite_stamp", [](idl::MapChunk& c) { c.stamp_s(std::nan("")); }},
      {"truncated", [](idl::MapChunk& c) { c.points_xyz().pop_back(); }},
      {"too_many_points", [](idl::MapChunk& c) { c.points_xyz().resize(3 * 1001, 1.0f); c.rgb().clear(); }},
      {"rgb_size_mismatch", [](idl::MapChunk& c) { c.rgb().pop_back(); }},
      {"non_finite_point", [](idl::MapChunk& c) { c.points_xyz()[4] = kNaNf; }},
      {"empty", [](idl::MapChunk& c) { c.points_xyz().clear(); c.rgb().clear(); }},
      {"point_too_far", [](idl::MapChunk& c) { c.points_xyz()[0] = 1e4f; }},
      {"voxel_size_out_of_range", [](idl::MapChunk& c) { c.voxel_size_m(0.0); }},
  };
  RejectionLog log;
  for (const Case& k : cases) {
    idl::MapChunk bad = good;
    k.spoil(bad);
    auto out = FromIdl(bad, Context());
    ASSERT_FALSE(out.ok()) << k.reason;
    EXPECT_THAT(out.status().message(), StartsWith(std::string(k.reason) + ":"));
    log.Reject("cmap/map_chunks", "robot 1", out.status());
  }
  for (const Case& k : cases) {
    EXPECT_EQ(log.by_reason().count(std::string("cmap/map_chunks/") + k.reason), 1u) << k.reason;
  }
  EXPECT_EQ(log.count("cmap/map_chunks"), cases.size());
}

TEST(MapConversions, EachMalformedTrajectoryIsRefusedWithItsNamedReason) {
  std::mt19937 rng(10);
  const idl::MapTrajectory good = ToIdl(RandomTrajectory(rng, 1, 6));
  struct Case {
    const char* reason;
    std::function<void(idl::MapTrajectory&)> spoil;
  };
  const std::vector<Case> cases = {
      {"unknown_robot", [](idl::MapTrajectory& t) { t.robot(9); }},
      {"invalid_header", [](idl::MapTrajectory& t) { t.incarnation(0); }},
      {"truncated", [](idl::MapTrajectory& t) { t.poses().pop_back(); }},
      {"truncated", [](idl::MapTrajectory& t) { t.stamps_s().pop_back(); }},
      {"non_finite_stamp", [](idl::MapTrajectory& t) { t.stamps_s()[1] = std::nan(""); }},
      {"too_many_keys", [](idl::MapTrajectory& t) {
         t.keys().resize(101, MakeKey(1, 0));
         t.poses().resize(7 * 101, 0.0);
       }},
      {"robot_key_mismatch", [](idl::MapTrajectory& t) { t.keys()[2] = MakeKey(2, 2); }},
      {"invalid_pose", [](idl::MapTrajectory& t) { t.poses()[7 * 3 + 6] *= 1.01; }},  // non-unit quaternion
      {"invalid_pose", [](idl::MapTrajectory& t) { t.poses()[7 * 1] = std::nan(""); }},
      {"duplicate_key", [](idl::MapTrajectory& t) {
         t.keys().push_back(t.keys()[0]);
         t.poses().insert(t.poses().end(), t.poses().begin(), t.poses().begin() + 7);
         t.stamps_s().push_back(t.stamps_s()[0]);
       }},
  };
  RejectionLog log;
  for (const Case& k : cases) {
    idl::MapTrajectory bad = good;
    k.spoil(bad);
    auto out = FromIdl(bad, Context());
    ASSERT_FALSE(out.ok()) << k.reason;
    EXPECT_THAT(out.status().message(), StartsWith(std::string(k.reason) + ":"));
    log.Reject("cmap/map_trajectories", "robot 1", out.status());
  }
  EXPECT_EQ(log.by_reason().at("cmap/map_trajectories/invalid_pose"), 2u);
  EXPECT_EQ(log.by_reason().at("cmap/map_trajectories/truncated"), 2u);
  EXPECT_EQ(log.total(), cases.size());
}

TEST(RejectionLog, ReasonIsTheLeadingSnakeCaseWordOrInvalid) {
  EXPECT_EQ(RefusalReason("non_finite_point: chunk b1 point 3"), "non_finite_point");
  EXPECT_EQ(RefusalReason("sender 3 is not a robot of this team"), "invalid");
  EXPECT_EQ(RefusalReason("Truncated: x"), "invalid");
  EXPECT_EQ(RefusalReason(""), "invalid");
}

}  // namespace
}  // namespace cmap::peers

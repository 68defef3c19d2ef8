// The persisted peer state: an exact round trip of a real robot's subgraph,
// and refusal of damaged files.
#include "peers/peer/peer_state.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "io/g2o_io.h"
#include "io/trajectory_io.h"
#include "test_paths.h"

namespace cmap::peers {
namespace {

using ::testing::HasSubstr;

TEST(PeerState, RoundTripsARobotSubgraphExactly) {
  auto team = ReadMultiRobotFolder(cmap::testing::SharedData("multirobot_distributed_mapper/blocks_world/4robots").string());
  ASSERT_TRUE(team.ok()) << team.status().ToString();
  PeerState state;
  state.incarnation = 4;
  state.source = "g2o 0123456789abcdef";
  state.problem = team->robots[2];
  ASSERT_GE(state.problem.separators.size(), 3u);
  const PoseConstraint& received = state.problem.separators[0];
  const PoseConstraint& detection = state.problem.separators[2];
  const RobotId far = KeyRobot(received.from) == 2 ? *KeyRobot(received.to) : *KeyRobot(received.from);
  state.provenance[{received.from, received.to}] = {far, SeparatorOrigin::kMatching};
  state.provenance[{detection.from, detection.to}] = {2, SeparatorOrigin::kDetection};
  state.team = {0, 1, 2, 3};
  ASSERT_TRUE(state.problem.inner.SetFixed(state.problem.inner.poses().begin()->first).ok());
  const std::string path = (std::filesystem::temp_directory_path() / "cmap_peer_state_test.json").string();
  ASSERT_TRUE(SavePeerState(path, state).ok());
  auto loaded = LoadPeerState(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_EQ(loaded->incarnation, 4u);
  EXPECT_EQ(loaded->source, state.source);
  EXPECT_EQ(NumReceivedSeparators(*loaded), 1);
  EXPECT_EQ(ProvenanceOf(*loaded, received).publisher, far);
  EXPECT_EQ(ProvenanceOf(*loaded, received).origin, SeparatorOrigin::kMatching);
  EXPECT_EQ(ProvenanceOf(*loaded, detection).publisher, 2);
  EXPECT_EQ(ProvenanceOf(*loaded, detection).origin, SeparatorOrigin::kDetection);
  EXPECT_EQ(ProvenanceOf(*loaded, state.problem.separators[1]).origin, SeparatorOrigin::kGiven);
  EXPECT_EQ(loaded->provenance.size(), state.problem.separators.size()) << "every separator is saved with its provenance";
  EXPECT_EQ(loaded->team, state.team);
  EXPECT_EQ(loaded->problem.robot, 2);
  EXPECT_EQ(FormatG2o(loaded->problem.inner), FormatG2o(state.problem.inner));
  ASSERT_EQ(loaded->problem.separators.size(), state.problem.separators.size());
  for (std::size_t i = 0; i < state.problem.separators.size(); ++i) {
    const auto& a = state.problem.separators[i];
    const auto& b = loaded->problem.separators[i];
    EXPECT_EQ(a.from, b.from);
    EXPECT_EQ(a.to, b.to);
    EXPECT_EQ(a.T_from_to.translation, b.T_from_to.translation);
    EXPECT_EQ(a.information, b.information);
  }
}

TEST(PeerState, RefusesDamagedFiles) {
  const auto dir = std::filesystem::temp_directory_path();
  EXPECT_EQ(LoadPeerState((dir / "cmap_no_such_state.json").string()).status().code(), StatusCode::kNotFound);
  const std::string torn = (dir / "cmap_torn_state.json").string();
  ASSERT_TRUE(WriteFileAtomically(torn, "{\"version\": 1, \"incarn").ok());
  EXPECT_THAT(LoadPeerState(torn).status().message(), HasSubstr("malformed state"));
  const std::string bad_pose = (dir / "cmap_bad_state.json").string();
  ASSERT_TRUE(WriteFileAtomically(bad_pose,
      R"({"version":1,"incarnation":1,"received_separators":0,"robot":0,"team":[0],)"
      R"("poses":[[1,[0,0,0,0,0,0,3]]],"inner":[],"fixed":[],"separators":[]})").ok());
  EXPECT_FALSE(LoadPeerState(bad_pose).ok());
}


// A state whose top-level fields are `fields` (JSON members, comma-terminated) around robot 0's
// two poses and one separator to robot 1 (with `provenance`, members led by a comma), written to
// a file of its own; the state loaded from it.
StatusOr<PeerState> LoadStateWith(const std::string& name, const std::string& fields,
                                  const std::string& separator_to = "7061644215716937728",
                                  const std::string& provenance = "") {
  const std::string path = (std::filesystem::temp_directory_path() / ("cmap_state_" + name + ".json")).string();
  const std::string I = "[1,0,0,0,0,0,1,0,0,0,0,1,0,0,0,1,0,0,1,0,1]";
  EXPECT_TRUE(WriteFileAtomically(path, "{" + fields +
      R"("poses":[[6989586621679009792,[0,0,0,0,0,0,1]],[6989586621679009793,[1,0,0,0,0,0,1]]],)"
      R"("inner":[],"fixed":[],"separators":[{"from":6989586621679009793,"to":)" + separator_to +
      R"(,"kind":2,"T_from_to":[2,0,0,0,0,0,1],"information_upper":)" + I + provenance + "}]}").ok());
  return LoadPeerState(path);
}

Status LoadWith(const std::string& name, const std::string& fields, const std::string& separator_to = "7061644215716937728") {
  return LoadStateWith(name, fields, separator_to).status();
}

TEST(PeerState, RefusesIdsOutsideTheKeyRangeAndNumbersThatAreNotIntegers) {
  const std::string ok = R"("version":1,"incarnation":1,"received_separators":1,)";
  EXPECT_TRUE(LoadWith("valid", ok + R"("robot":0,"team":[0,1],)").ok());
  EXPECT_THAT(LoadWith("robot", ok + R"("robot":99,"team":[0,1],)").message(), HasSubstr("robot 99 is not in [0, 52)"));
  EXPECT_THAT(LoadWith("team", ok + R"("robot":0,"team":[0,-5],)").message(), HasSubstr("team robot -5"));
  EXPECT_THAT(LoadWith("float", R"("version":1,"incarnation":1e30,"received_separators":1,"robot":0,"team":[0],)").message(),
              HasSubstr("incarnation must be an integer"));
  EXPECT_THAT(LoadWith("received", R"("version":1,"incarnation":1,"received_separators":5,"robot":0,"team":[0],)").message(),
              HasSubstr("received_separators 5"));
  EXPECT_THAT(LoadWith("base", ok + R"("robot":0,"team":[0],)", "18446744073709551615").message(),
              HasSubstr("does not join one own vertex to another robot's"));
}

// Format 2 names each separator's publisher, one of its two robots, and an
// origin the wire knows; format 1's count of received separators still loads,
// the tail of the list taken as received from the robot at the other end.
TEST(PeerState, EachSeparatorKeepsItsPublisherAndFormatOneStillLoads) {
  const std::string v2 = R"("version":2,"incarnation":1,"robot":0,"team":[0,1],)";
  auto ok = LoadStateWith("v2", v2, "7061644215716937728", R"(,"publisher":1,"origin":1)");
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_EQ(NumReceivedSeparators(*ok), 1);
  EXPECT_EQ(ProvenanceOf(*ok, ok->problem.separators[0]).origin, SeparatorOrigin::kMatching);
  EXPECT_THAT(LoadStateWith("v2_stranger", v2, "7061644215716937728", R"(,"publisher":3,"origin":1)").status().message(),
              HasSubstr("publisher 3 is neither of its robots"));
  EXPECT_THAT(LoadStateWith("v2_origin", v2, "7061644215716937728", R"(,"publisher":0,"origin":7)").status().message(),
              HasSubstr("origin 7"));
  EXPECT_THAT(LoadStateWith("v2_missing", v2).status().message(), HasSubstr("malformed state"));
  auto legacy = LoadStateWith("v1", R"("version":1,"incarnation":1,"received_separators":1,"robot":0,"team":[0,1],)");
  ASSERT_TRUE(legacy.ok()) << legacy.status().ToString();
  EXPECT_EQ(ProvenanceOf(*legacy, legacy->problem.separators[0]).publisher, 1);
  auto own = LoadStateWith("v1_own", R"("version":1,"incarnation":1,"received_separators":0,"robot":0,"team":[0,1],)");
  ASSERT_TRUE(own.ok());
  EXPECT_EQ(NumReceivedSeparators(*own), 0);
}

}  // namespace
}  // namespace cmap::peers

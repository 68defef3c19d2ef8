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
  state.received_separators = 3;
  state.team = {0, 1, 2, 3};
  ASSERT_TRUE(state.problem.inner.SetFixed(state.problem.inner.poses().begin()->first).ok());
  const std::string path = (std::filesystem::temp_directory_path() / "cmap_peer_state_test.json").string();
  ASSERT_TRUE(SavePeerState(path, state).ok());
  auto loaded = LoadPeerState(path);
  ASSERT_TRUE(loaded.ok()) << loaded.status().ToString();
  EXPECT_EQ(loaded->incarnation, 4u);
  EXPECT_EQ(loaded->source, state.source);
  EXPECT_EQ(loaded->received_separators, 3);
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
// two poses and one separator to robot 1, written to a file of its own; the status of loading it.
Status LoadWith(const std::string& name, const std::string& fields, const std::string& separator_to = "7061644215716937728") {
  const std::string path = (std::filesystem::temp_directory_path() / ("cmap_state_" + name + ".json")).string();
  const std::string I = "[1,0,0,0,0,0,1,0,0,0,0,1,0,0,0,1,0,0,1,0,1]";
  EXPECT_TRUE(WriteFileAtomically(path, "{" + fields +
      R"("poses":[[6989586621679009792,[0,0,0,0,0,0,1]],[6989586621679009793,[1,0,0,0,0,0,1]]],)"
      R"("inner":[],"fixed":[],"separators":[{"from":6989586621679009793,"to":)" + separator_to +
      R"(,"kind":2,"T_from_to":[2,0,0,0,0,0,1],"information_upper":)" + I + "}]}").ok());
  return LoadPeerState(path).status();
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

}  // namespace
}  // namespace cmap::peers

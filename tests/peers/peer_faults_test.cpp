// cmap-peer processes under faults, each test on its own DDS domain over
// loopback: a peer SIGKILLed mid-round (the others still finish at the
// optimum of what they can still use, and exit 0), the same peer restarted (it recovers its state
// from disk, rejoins with a new incarnation, and the team reaches the full-team optimum), and an
// intruder publishing malformed samples (counted as rejected, ignored).
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <limits>
#include <random>
#include <sstream>
#include <thread>

#include "ConsensusPubSubTypes.h"
#include "MappingPubSubTypes.h"
#include "consensus/team.h"
#include "graph/chi2.h"
#include "graph/pose_graph_solver.h"
#include "io/g2o_io.h"
#include "peer_team.h"
#include "peers/dds/conversions.h"
#include "peers/peer/peer_state.h"
#include "raw_participant.h"
#include "test_paths.h"

namespace cmap::peers {
namespace {

using testing::PeerTeam;
using testing::WaitFor;

using testing::SplitBlocks;

// Waits until robot `r` is inside a round: it has solved but not finished.
bool WaitMidRound(PeerTeam& team, RobotId r) {
  return WaitFor([&] {
    const auto j = team.Status(r);
    return !j.is_null() && !j.value("done", true) && j["sweeps"].value("rotation", 0) >= 1;
  }, 20.0);
}

// Stops `robots` (each must exit 0) and checks the team's estimates against
// the centralised optimum of the whole team's graph.
void StopAndExpectOptimal(PeerTeam& team, const std::vector<RobotId>& robots) {
  for (RobotId r : robots) EXPECT_EQ(team.Stop(r), 0) << "robot " << r;
  const SwarmResult result = team.Evaluate();
  ASSERT_TRUE(result.message.empty()) << result.message;
  EXPECT_LE(result.relative_gap, 1e-4) << "final " << result.final_chi2 << " centralised "
                                       << result.centralised_chi2;
}

TEST(PeerFaults, KilledMidRoundTheOthersConvergeAndExitZero) {
  const TeamData data = SplitBlocks("kill_data", 3);
  PeerTeam team("kill", 161, data);
  team.StartAll();
  ASSERT_TRUE(WaitMidRound(team, 1)) << "robot 1 never started a round";
  team.Process(1).Signal(SIGKILL);
  EXPECT_TRUE(WaitFor([&] { return team.Converged({0, 2}); }, 30.0))
      << team.Status(0).dump() << "\n" << team.Status(2).dump();
  EXPECT_FALSE(team.Process(1).Running());
  EXPECT_EQ(team.Process(1).ExitStatus(), -SIGKILL);
  EXPECT_EQ(team.Stop(0), 0);
  EXPECT_EQ(team.Stop(2), 0);
  // Robot 1 died in stage 1 or 2 (its status.json lags: one written as it
  // died showed stage-2 corrections sent while the last complete one said
  // stage 1). Either way the survivors reach the optimum of what they can
  // still use: without its separators when it died in stage 1, with its
  // vertices held where they were when it died in stage 2.
  const double gap = testing::SurvivorsGap(data, {1}, [&](RobotId r) { return team.OutDir(r); });
  EXPECT_LE(gap, 1e-4);
  EXPECT_GE(gap, -1e-9) << "below the survivors' optimum: the reference is wrong";
}

TEST(PeerFaults, RestartedPeerRecoversItsStateAndTheTeamReachesTheOptimum) {
  const TeamData data = SplitBlocks("restart_data", 3);
  PeerTeam team("restart", 162, data);
  team.StartAll();
  ASSERT_TRUE(WaitMidRound(team, 1));
  const auto first_life = team.Status(1).value("incarnation", 0u);
  team.Process(1).Signal(SIGKILL);
  ASSERT_TRUE(WaitFor([&] { return team.Converged({0, 2}); }, 30.0));

  ASSERT_TRUE(team.Start(1));
  ASSERT_TRUE(WaitFor([&] { return team.Converged({0, 1, 2}); }, 30.0))
      << team.Status(0).dump() << "\n" << team.Status(1).dump();
  const auto restarted = team.Status(1);
  EXPECT_TRUE(restarted.value("recovered", false));
  EXPECT_GT(restarted.value("incarnation", 0u), first_life) << "a recovered life counts on from the persisted one";
  StopAndExpectOptimal(team, {0, 1, 2});
}

// A robot restarted without its state (a new --out, a wiped disk, replaced
// hardware) starts its graph from its data again; its new life must still
// be newer than the one the others remember, or they take its messages for
// a previous life's and the team splits for good. Here robot 1 has lived
// twice (a restart from its state) before it is wiped.
TEST(PeerFaults, PeerRestartedWithoutItsStateRejoinsAsANewLife) {
  const TeamData data = SplitBlocks("fresh_data", 3);
  PeerTeam team("fresh", 169, data);
  team.StartAll();
  ASSERT_TRUE(WaitFor([&] { return team.Converged({0, 1, 2}); }, 30.0));
  auto kill_one = [&] {
    team.Process(1).Signal(SIGKILL);
    return WaitFor([&] { return team.Status(0).value("live_robots", std::vector<int>{}) == std::vector<int>{0, 2}; },
                   10.0);
  };
  ASSERT_TRUE(kill_one());
  ASSERT_TRUE(team.Start(1));  // from its state: the second life
  ASSERT_TRUE(WaitFor([&] { return team.Converged({0, 1, 2}); }, 30.0));
  const auto second = team.Status(1).value("incarnation", 0u);
  ASSERT_TRUE(kill_one());
  for (const char* file : {"state.json", "status.json", "estimate.g2o", "estimate.tum"}) {
    std::filesystem::remove(team.OutDir(1) + "/" + file);
  }
  ASSERT_TRUE(team.Start(1));
  EXPECT_TRUE(WaitFor([&] { return team.Converged({0, 1, 2}); }, 20.0))
      << team.Status(0).dump() << "\n" << team.Status(1).dump();
  const auto fresh = team.Status(1);
  EXPECT_FALSE(fresh.value("recovered", true));
  EXPECT_GT(fresh.value("incarnation", 0u), second);
  StopAndExpectOptimal(team, {0, 1, 2});
}

// SIGKILL at arbitrary moments while robot 1 writes its state (persisted
// every 0.05 s here) never leaves a state.json it cannot read, and the
// next start clears the temporary files the killed writes left.
TEST(PeerFaults, KillsDuringStateWritesLeaveAReadableState) {
  const TeamData data = SplitBlocks("torn_data", 3);
  PeerTeam team("torn", 170, data);
  team.StartAll();
  std::mt19937 random(7);
  std::uniform_int_distribution<int> delay_ms(20, 400);
  int states = 0;
  for (int life = 0; life < 8; ++life) {
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(random)));
    team.Process(1).Signal(SIGKILL);
    ASSERT_TRUE(WaitFor([&] { return !team.Process(1).Running(); }, 5.0));
    const std::string state = team.OutDir(1) + "/state.json";
    if (std::filesystem::exists(state)) {
      const auto loaded = LoadPeerState(state);
      EXPECT_TRUE(loaded.ok()) << "life " << life << ": " << loaded.status().ToString();
      ++states;
    }
    ASSERT_TRUE(team.Start(1));
  }
  EXPECT_GT(states, 0) << "no kill came after a state was written: the test checked nothing";
  ASSERT_TRUE(WaitFor([&] { return team.Converged({0, 1, 2}); }, 30.0))
      << team.Status(0).dump() << "\n" << team.Status(1).dump();
  const std::string pid = std::to_string(team.Process(1).pid());
  for (const auto& entry : std::filesystem::directory_iterator(team.OutDir(1))) {
    const std::string name = entry.path().filename().string();
    const auto tmp = name.find(".tmp.");
    if (tmp == std::string::npos) continue;
    EXPECT_EQ(name.substr(tmp + 5), pid) << name << " is a dead life's";
  }
  StopAndExpectOptimal(team, {0, 1, 2});
}

// A state.json built from other data (another folder, here the same world
// split among three robots instead of two) is refused with the way out named,
// and --fresh takes it: resuming it would have mixed two graphs.
TEST(PeerFaults, AStateBuiltFromOtherDataIsRefusedUnlessFresh) {
  const TeamData data = SplitBlocks("stale_data", 2);
  const TeamData other = SplitBlocks("stale_other", 3);
  PeerTeam team("stale", 184, data);
  team.StartAll();
  ASSERT_TRUE(WaitFor([&] { return team.Converged({0, 1}); }, 30.0));
  for (RobotId r : {0, 1}) EXPECT_EQ(team.Stop(r), 0);
  ASSERT_TRUE(team.Start(0, {"--data", other.folder}));
  ASSERT_TRUE(WaitFor([&] { return !team.Process(0).Running(); }, 10.0)) << "it resumed the state";
  EXPECT_EQ(team.Process(0).ExitStatus(), 1);
  const auto log = ReadFileToString(team.OutDir(0) + "/peer.log");
  ASSERT_TRUE(log.ok());
  EXPECT_NE(log->find("was built from other data"), std::string::npos) << *log;
  EXPECT_NE(log->find("--fresh"), std::string::npos) << *log;
  ASSERT_TRUE(team.Start(0, {"--data", other.folder, "--fresh"}));
  ASSERT_TRUE(WaitFor([&] { return !team.Status(0).is_null(); }, 10.0)) << "it did not start with --fresh";
  const auto status = team.Status(0);
  EXPECT_FALSE(status.value("recovered", true));
  EXPECT_EQ(status.value("poses", 0), static_cast<int>(other.team.robots[0].inner.num_poses()));
  EXPECT_EQ(team.Stop(0), 0);
}

// Two robots that measure each other at one stamp hold two constraints
// between the same poses, A->B and B->A, each known at first only to the
// robot that made it. Both must end up holding both: a peer that took the
// other's as a duplicate of its own optimised a different team graph
// (lunar_team never converged over DDS that way).
TEST(PeerFaults, OppositeSeparatorsBetweenOnePairOfPosesReachBothRobots) {
  TeamData data = SplitBlocks("mutual_data", 2);
  const std::string file1 = data.folder + "/1.g2o";
  auto text = ReadFileToString(file1);
  ASSERT_TRUE(text.ok()) << text.status().ToString();
  // The first separator of robot 1's file, reversed: its endpoints swapped
  // and its measurement inverted, appended to robot 1's file only.
  std::istringstream lines(*text);
  std::string extra;
  for (std::string line; std::getline(lines, line) && extra.empty();) {
    std::istringstream in(line);
    std::string tag;
    Key from = 0, to = 0;
    double v[7];
    in >> tag >> from >> to;
    if (tag != "EDGE_SE3:QUAT" || KeyRobot(from) == KeyRobot(to)) continue;
    for (double& x : v) in >> x;
    const Pose3 T = Pose3(Eigen::Quaterniond(v[6], v[3], v[4], v[5]).normalized(),
                          Eigen::Vector3d(v[0], v[1], v[2])).Inverse();
    extra = fmt::format("EDGE_SE3:QUAT {} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}", to, from,
                        T.translation.x(), T.translation.y(), T.translation.z(), T.rotation.x(),
                        T.rotation.y(), T.rotation.z(), T.rotation.w());
    for (int i = 0; i < 6; ++i) {
      for (int j = i; j < 6; ++j) extra += i == j ? " 100" : " 0";
    }
  }
  ASSERT_FALSE(extra.empty()) << file1 << " holds no separator";
  const std::size_t seps0 = data.team.robots[0].separators.size();
  ASSERT_TRUE(WriteFileAtomically(file1, *text + extra + "\n").ok());
  // Reading the folder gives robot 0 the copy its file lacks
  // (ReconcileSeparators); over DDS each peer also takes the other's.
  auto reread = ReadMultiRobotFolder(data.folder);
  ASSERT_TRUE(reread.ok()) << reread.status().ToString();
  data.team = std::move(*reread);
  ASSERT_EQ(data.team.robots[0].separators.size(), seps0 + 1);
  ASSERT_EQ(data.team.robots[1].separators.size(), seps0 + 1);

  PeerTeam team("mutual", 165, data);
  team.StartAll();
  ASSERT_TRUE(WaitFor([&] { return team.Converged({0, 1}); }, 30.0))
      << team.Status(0).dump() << "\n" << team.Status(1).dump();
  EXPECT_EQ(team.Status(0).value("separators", 0), static_cast<int>(seps0 + 1))
      << "robot 0 dropped robot 1's opposite measurement";
  EXPECT_EQ(team.Status(1).value("separators", 0), static_cast<int>(seps0 + 1));
  for (RobotId r : {0, 1}) EXPECT_EQ(team.Stop(r), 0) << "robot " << r;
}

// Once failed about one run in three, for three reasons now fixed: the
// resumed agent judged a sweep without a peer it thought silent (an agent
// now starts a new round when a robot it went on without speaks again);
// agents summed sweep costs in different orders and one stopped a sweep
// early; and, about one run in twenty under load, Fast DDS never re-matched
// the endpoints of the resumed peer and one whose lease on it had expired
// (the peer now rejoins with a new participant, DdsTransport::Rejoin).
TEST(PeerFaults, PausedPeerIsDroppedThenRejoinsTheNextRound) {
  const TeamData data = SplitBlocks("pause_data", 3);
  PeerTeam team("pause", 164, data);
  team.StartAll();
  ASSERT_TRUE(WaitMidRound(team, 1));
  const auto paused_life = team.Status(1).value("incarnation", 0u);
  team.Process(1).Signal(SIGSTOP);
  // Its liveliness lapses; the others finish the round without it.
  ASSERT_TRUE(WaitFor([&] {
    return !team.Status(0).is_null() && team.Status(0).value("live_robots", std::vector<int>{}) ==
                                            std::vector<int>{0, 2};
  }, 10.0));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  team.Process(1).Signal(SIGCONT);
  ASSERT_TRUE(WaitFor([&] { return team.Converged({0, 1, 2}); }, 30.0))
      << team.Status(0).dump() << "\n" << team.Status(1).dump();
  EXPECT_EQ(team.Status(1).value("incarnation", 0u), paused_life) << "a paused peer keeps its incarnation";
  StopAndExpectOptimal(team, {0, 1, 2});
}

// Publishes malformed samples in the name of robot 1 until stopped.
void PublishGarbage(int domain, const std::atomic<bool>& stop) {
  DdsOptions options;
  options.domain_id = domain;
  options.loopback_only = true;
  testing::RawParticipant intruder(-1, options);  // a participant no peer names
  consensus::Header h{1, 7, 1, consensus::Phase::kRotation, 1};
  consensus::PoseEstimates est{h, {{MakeKey(1, 0), Pose3()}, {MakeKey(1, 1), Pose3()}}};
  idl::PoseEstimates wrong_size = ToIdl(est, idl::kBroadcast);
  wrong_size.poses().pop_back();
  consensus::RotationEstimates rot{h, {{MakeKey(1, 0), Eigen::Matrix3d::Identity()}}};
  idl::RotationEstimates nan = ToIdl(rot, idl::kBroadcast);
  nan.rotations()[4] = std::numeric_limits<double>::quiet_NaN();
  consensus::PeerStatus status;
  status.header = h;
  idl::PeerStatus bad_status = ToIdl(status, idl::kBroadcast);
  bad_status.cost(std::numeric_limits<double>::infinity());
  SeparatorSample sep;
  sep.constraint.from = MakeKey(0, 0);
  sep.constraint.to = MakeKey(1, 0);
  sep.publisher = 1;
  idl::SeparatorConstraint indefinite = ToIdl(sep);
  indefinite.information_upper()[20] = -1.0;
  while (!stop) {
    intruder.Write<idl::PoseEstimatesPubSubType>(PoseEstimatesQos(options), wrong_size);
    intruder.Write<idl::RotationEstimatesPubSubType>(RotationEstimatesQos(options), nan);
    intruder.Write<idl::PeerStatusPubSubType>(PeerStatusQos(options), bad_status);
    intruder.Write<idl::SeparatorConstraintPubSubType>(SeparatorsQos(), indefinite);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

TEST(PeerFaults, MalformedSamplesAreCountedAndIgnored) {
  const TeamData data = SplitBlocks("malformed_data", 2);
  PeerTeam team("malformed", 163, data);
  std::atomic<bool> stop{false};
  std::thread intruder(PublishGarbage, 163, std::cref(stop));
  team.StartAll();
  const bool converged = WaitFor([&] { return team.Converged({0, 1}); }, 40.0);
  // Keep publishing a little after convergence: the peers must stay up.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  stop = true;
  intruder.join();
  ASSERT_TRUE(converged) << team.Status(0).dump();
  for (RobotId r : {0, 1}) {
    EXPECT_TRUE(team.Process(r).Running()) << "robot " << r;
    const auto topics = team.Status(r)["topics"];
    for (const char* topic : {"cmap/pose_estimates", "cmap/rotation_estimates", "cmap/peer_status",
                              "cmap/separators"}) {
      EXPECT_GE(topics[topic].value("samples_rejected", 0), 1) << "robot " << r << " " << topic;
    }
  }
  for (RobotId r : {0, 1}) EXPECT_EQ(team.Stop(r), 0);
  const SwarmResult result = team.Evaluate();
  ASSERT_TRUE(result.message.empty()) << result.message;
  EXPECT_LE(result.relative_gap, 1e-4) << "final " << result.final_chi2;
}

// A well-formed separator naming a vertex this robot does not have (robot 2
// claims one to robot 0's vertex 999) cannot be used; the peer says so and
// counts it by reason, where before it vanished without a word while its
// sender went on using it.
TEST(PeerFaults, ASeparatorToAVertexThePeerLacksIsCountedByReason) {
  const TeamData data = SplitBlocks("unknown_vertex_data", 3);
  PeerTeam team("unknown_vertex", 185, data);
  ASSERT_TRUE(team.Start(0));
  DdsOptions options;
  options.domain_id = 185;
  options.loopback_only = true;
  testing::RawParticipant robot2(2, options);
  SeparatorSample sample;
  sample.publisher = 2;
  sample.constraint.from = data.team.robots[2].inner.poses().begin()->first;
  sample.constraint.to = MakeKey(0, 999);
  sample.constraint.T_from_to = Pose3();
  sample.constraint.information = Matrix6d::Identity();
  auto reason = [&] {
    const auto status = team.Status(0);
    if (status.is_null()) return 0;
    return status["rejections_by_reason"].value("cmap/separators/unknown_own_vertex", 0);
  };
  ASSERT_TRUE(WaitFor([&] {
    robot2.Write<idl::SeparatorConstraintPubSubType>(SeparatorsQos(), ToIdl(sample));
    return reason() >= 1;
  }, 15.0)) << team.Status(0).dump();
  EXPECT_TRUE(team.Process(0).Running());
  EXPECT_EQ(team.Stop(0), 0);
  const auto log = ReadFileToString(team.OutDir(0) + "/peer.log");
  ASSERT_TRUE(log.ok());
  EXPECT_NE(log->find("unknown_own_vertex"), std::string::npos) << *log;
}

// A restarted peer republishes the separators it published itself, under
// their origin, and none it received: its state says who published each
// (a count of received ones, taken as the tail of the list, did not once
// online detections and team matches were appended after them).
TEST(PeerFaults, ARestartedPeerRepublishesItsOwnSeparatorsAndNoneItReceived) {
  const TeamData data = SplitBlocks("republish_data", 3);
  PeerTeam team("republish", 229, data);
  team.StartAll();
  ASSERT_TRUE(WaitFor([&] { return team.Converged({0, 1, 2}); }, 30.0)) << team.Status(0).dump();
  ASSERT_EQ(team.Stop(0), 0);
  const std::string path = team.OutDir(0) + "/state.json";
  auto state = LoadPeerState(path);
  ASSERT_TRUE(state.ok()) << state.status().ToString();
  const auto& held = state->problem.separators;
  ASSERT_GE(held.size(), 2u);
  const PoseConstraint &received = held.front(), &detection = held.back();
  const RobotId far = KeyRobot(received.from) == 0 ? *KeyRobot(received.to) : *KeyRobot(received.from);
  state->provenance[{received.from, received.to}] = {far, SeparatorOrigin::kMatching};
  state->provenance[{detection.from, detection.to}] = {0, SeparatorOrigin::kDetection};
  ASSERT_TRUE(SavePeerState(path, *state).ok());

  DdsOptions options;
  options.domain_id = 229;
  options.loopback_only = true;
  testing::RawParticipant listener(1, options);
  auto* reader = listener.Reader<idl::SeparatorConstraintPubSubType>(SeparatorsQos());
  ASSERT_NE(reader, nullptr);
  ASSERT_TRUE(team.Start(0));
  std::map<std::pair<Key, Key>, int> published;  // -> origin
  // Until every own one is in, and a second longer for one that should not be.
  auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  bool all_in = false;
  while (std::chrono::steady_clock::now() < end) {
    if (!all_in && published.size() + 1 >= held.size()) {
      all_in = true;
      end = std::chrono::steady_clock::now() + std::chrono::seconds(1);
    }
    idl::SeparatorConstraint sample;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data || sample.publisher() != 0) continue;
      published[{MakeKey(sample.from_robot(), sample.from_index()), MakeKey(sample.to_robot(), sample.to_index())}] =
          sample.origin();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  EXPECT_EQ(published.size(), held.size() - 1) << "every own separator, once each";
  EXPECT_EQ(published.count({received.from, received.to}), 0u) << "one received from robot " << far;
  ASSERT_EQ(published.count({detection.from, detection.to}), 1u);
  EXPECT_EQ(published.at({detection.from, detection.to}), static_cast<int>(SeparatorOrigin::kDetection));
  EXPECT_EQ(published.at({held[1].from, held[1].to}), static_cast<int>(SeparatorOrigin::kGiven));
  EXPECT_TRUE(WaitFor([&] { return team.Converged({0, 1, 2}); }, 30.0)) << team.Status(0).dump();
  for (RobotId r : {0, 1, 2}) EXPECT_EQ(team.Stop(r), 0) << "robot " << r;
  auto again = LoadPeerState(path);  // the second life kept what it was told
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(ProvenanceOf(*again, received).publisher, far);
  EXPECT_EQ(ProvenanceOf(*again, detection).origin, SeparatorOrigin::kDetection);
}

}  // namespace
}  // namespace cmap::peers

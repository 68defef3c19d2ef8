// LiveSet on its own: the discovery and liveliness callbacks are plain calls
// here, with made-up GUIDs, so no DDS entity is created.
#include "peers/dds/live_set.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <thread>

#include "peers/dds/qos.h"

namespace cmap::peers {
namespace {

using ::testing::ElementsAre;

LiveSet::GuidPrefix Participant(int n) {
  LiveSet::GuidPrefix prefix;
  prefix.value[0] = static_cast<eprosima::fastrtps::rtps::octet>(n);
  prefix.value[11] = 0x5a;
  return prefix;
}

LiveSet::Guid Writer(int participant, std::uint32_t entity) {
  return LiveSet::Guid(Participant(participant), eprosima::fastrtps::rtps::EntityId_t(entity));
}

TEST(LiveSet, AlwaysHoldsItselfEvenAlone) {
  LiveSet live(4);
  EXPECT_THAT(live.Robots(), ElementsAre(4));
  live.Clear();
  EXPECT_THAT(live.Robots(), ElementsAre(4));
}

TEST(LiveSet, ARobotIsLiveWhileAMatchedWriterOfItsParticipantHoldsItsLease) {
  LiveSet live(0);
  live.ParticipantDiscovered(Participant(1), ParticipantName(1));
  EXPECT_THAT(live.Robots(), ElementsAre(0)) << "discovered, but no status writer matched yet";
  live.WriterMatched(Writer(1, 0x103), true);
  EXPECT_THAT(live.Robots(), ElementsAre(0, 1));
  live.WriterLiveliness(Writer(1, 0x103), false);
  EXPECT_THAT(live.Robots(), ElementsAre(0)) << "lease lapsed (a paused peer)";
  live.WriterLiveliness(Writer(1, 0x103), true);
  EXPECT_THAT(live.Robots(), ElementsAre(0, 1)) << "resumed";
  live.WriterMatched(Writer(1, 0x103), false);
  EXPECT_THAT(live.Robots(), ElementsAre(0));
  live.WriterLiveliness(Writer(1, 0x103), true);
  EXPECT_THAT(live.Robots(), ElementsAre(0))
      << "liveliness of an unmatched writer must not bring it back";
}

// With DDS Security, a name the participant's certificate does not back
// makes it an impostor: of no robot, never live.
TEST(LiveSet, AParticipantWhoseCertificateIsAnotherRobotsIsAnImpostor) {
  // Participant n holds robot n's certificate.
  LiveSet live(0, [](const LiveSet::GuidPrefix& p, RobotId robot) { return p.value[0] == robot; });
  live.ParticipantDiscovered(Participant(3), ParticipantName(1));
  live.WriterMatched(Writer(3, 0x103), true);
  EXPECT_EQ(live.RobotOf(Participant(3)), -1);
  EXPECT_TRUE(live.IsImpostor(Participant(3)));
  EXPECT_THAT(live.Robots(), ElementsAre(0));
  live.ParticipantDiscovered(Participant(1), ParticipantName(1));
  live.WriterMatched(Writer(1, 0x103), true);
  EXPECT_FALSE(live.IsImpostor(Participant(1)));
  EXPECT_THAT(live.Robots(), ElementsAre(0, 1));
  live.ParticipantRemoved(Participant(3));
  EXPECT_FALSE(live.IsImpostor(Participant(3)));
}

TEST(LiveSet, AWriterCountsOnceItsParticipantIsKnownWhateverTheOrder) {
  LiveSet live(0);
  live.WriterMatched(Writer(2, 0x103), true);
  EXPECT_THAT(live.Robots(), ElementsAre(0)) << "whose writer is this?";
  live.ParticipantDiscovered(Participant(2), ParticipantName(2));
  EXPECT_THAT(live.Robots(), ElementsAre(0, 2));
  EXPECT_EQ(live.RobotOf(Participant(2)), 2);
}

TEST(LiveSet, LiveWhileAnyOfItsWritersIs) {
  LiveSet live(0);
  live.ParticipantDiscovered(Participant(3), ParticipantName(3));
  live.WriterMatched(Writer(3, 0x103), true);
  live.WriterMatched(Writer(3, 0x203), true);
  live.WriterLiveliness(Writer(3, 0x103), false);
  EXPECT_THAT(live.Robots(), ElementsAre(0, 3));
  live.WriterLiveliness(Writer(3, 0x203), false);
  EXPECT_THAT(live.Robots(), ElementsAre(0));
}

// A restarted peer comes back with a new participant: removing the old one
// (its lease expired) must not take the new one's writers with it.
TEST(LiveSet, ARestartedPeersNewParticipantOutlivesItsOldOne) {
  LiveSet live(0);
  live.ParticipantDiscovered(Participant(10), ParticipantName(1));
  live.WriterMatched(Writer(10, 0x103), true);
  live.ParticipantDiscovered(Participant(11), ParticipantName(1));
  live.WriterMatched(Writer(11, 0x103), true);
  live.ParticipantRemoved(Participant(10));
  EXPECT_THAT(live.Robots(), ElementsAre(0, 1));
  EXPECT_EQ(live.RobotOf(Participant(10)), -1);
  EXPECT_EQ(live.RobotOf(Participant(11)), 1);
  live.ParticipantRemoved(Participant(11));
  EXPECT_THAT(live.Robots(), ElementsAre(0));
  // A writer of the removed participant that matches again without a new
  // discovery maps to no robot.
  live.WriterMatched(Writer(11, 0x103), true);
  EXPECT_THAT(live.Robots(), ElementsAre(0));
}

TEST(LiveSet, IgnoresParticipantsOfOtherApplications) {
  LiveSet live(0);
  for (const char* name :
       {"", "ros2_node", "cmap-peer/", "cmap-peer/x", "cmap-peer/-1", "cmap-peer/52"}) {
    live.ParticipantDiscovered(Participant(20), name);
    live.WriterMatched(Writer(20, 0x103), true);
    EXPECT_EQ(live.RobotOf(Participant(20)), -1) << '"' << name << '"';
    EXPECT_THAT(live.Robots(), ElementsAre(0)) << '"' << name << '"';
  }
}

TEST(LiveSet, ClearForgetsEveryoneButItself) {
  LiveSet live(2);
  live.ParticipantDiscovered(Participant(1), ParticipantName(1));
  live.WriterMatched(Writer(1, 0x103), true);
  live.Clear();
  EXPECT_THAT(live.Robots(), ElementsAre(2));
  EXPECT_EQ(live.RobotOf(Participant(1)), -1);
}

// Fed from listener threads while the agent reads: the calls must be safe
// together (run under TSan to see a race; here, no crash and a sane end).
TEST(LiveSet, CallbacksFromSeveralThreadsWhileTheAgentReads) {
  LiveSet live(0);
  std::vector<std::thread> threads;
  for (int r = 1; r <= 4; ++r) {
    threads.emplace_back([&live, r] {
      live.ParticipantDiscovered(Participant(r), ParticipantName(r));
      for (int i = 0; i < 2000; ++i) {
        live.WriterMatched(Writer(r, 0x103), true);
        live.WriterLiveliness(Writer(r, 0x103), i % 2 == 0);
      }
      live.WriterLiveliness(Writer(r, 0x103), true);
    });
  }
  for (int i = 0; i < 2000; ++i) EXPECT_TRUE(live.Robots().count(0));
  for (auto& t : threads) t.join();
  EXPECT_THAT(live.Robots(), ElementsAre(0, 1, 2, 3, 4));
}

}  // namespace
}  // namespace cmap::peers

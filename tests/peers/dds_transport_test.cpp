// DdsTransport between participants of one process over loopback UDP:
// addressed and broadcast delivery, liveliness, durable separators for late
// joiners, and dropping of malformed or forged samples. Each test uses its
// own DDS domain.
#include "peers/dds/dds_transport.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <limits>
#include <thread>

#include "ConsensusPubSubTypes.h"
#include "dds_test_util.h"
#include "peers/dds/conversions.h"
#include "raw_participant.h"
#include "wait_for.h"

namespace cmap::peers {
namespace {

using testing::Estimates;
using testing::Loopback;
using testing::Open;
using testing::RefineHeader;
using testing::WaitFor;

using ::testing::ElementsAre;

// Receives until `n` messages arrived or `timeout_s` passed.
std::vector<consensus::Message> ReceiveN(DdsTransport& t, std::size_t n, double timeout_s = 5.0) {
  std::vector<consensus::Message> out;
  WaitFor([&] {
    while (auto m = t.Receive()) out.push_back(std::move(*m));
    return out.size() >= n;
  }, timeout_s);
  return out;
}

TEST(DdsTransport, DeliversAddressedAndBroadcastMessages) {
  auto a = Open(0, 150), b = Open(1, 150), c = Open(2, 150);
  ASSERT_TRUE(a && b && c);
  ASSERT_TRUE(WaitFor([&] { return a->LiveRobots().size() == 3 && b->LiveRobots().size() == 3 &&
                                   c->LiveRobots().size() == 3; }));
  EXPECT_THAT(a->LiveRobots(), ElementsAre(0, 1, 2));

  // Large enough to be fragmented: 3000 poses, 168 kB. The liveliness match
  // can precede the match of this topic's endpoints (volatile: a sample
  // written before it is lost), so send until it arrives, as agents resend.
  std::vector<consensus::Message> got;
  ASSERT_TRUE(WaitFor([&] {
    a->Send(1, Estimates(0, 3000));
    got = ReceiveN(*b, 1, 0.2);
    return !got.empty();
  }));
  ASSERT_EQ(got.size(), 1u);
  const auto& est = std::get<consensus::PoseEstimates>(got[0]);
  EXPECT_EQ(est.header.sender, 0);
  ASSERT_EQ(est.values.size(), 3000u);
  EXPECT_EQ(est.values[2999].second.translation.x(), 2999.0);

  consensus::PeerStatus status;
  status.header = RefineHeader(0);
  status.neighbours = {{1, 2}};
  std::vector<consensus::Message> at_b, at_c;
  ASSERT_TRUE(WaitFor([&] {
    a->Broadcast(status);
    if (at_b.empty()) at_b = ReceiveN(*b, 1, 0.2);
    if (at_c.empty()) at_c = ReceiveN(*c, 1, 0.2);
    return !at_b.empty() && !at_c.empty();
  }));
  ASSERT_GE(at_c.size(), 1u) << "the broadcast did not reach robot 2";
  EXPECT_TRUE(std::holds_alternative<consensus::PeerStatus>(at_c[0]))
      << "robot 2 received the message addressed to robot 1";
  EXPECT_FALSE(a->Receive().has_value()) << "a peer must not receive its own messages";

  const auto stats = a->stats();
  const auto sent = stats.at("cmap/pose_estimates").samples_sent;
  EXPECT_GE(sent, 1u);
  EXPECT_GT(stats.at("cmap/pose_estimates").bytes_sent, sent * 3000u * 56);
  EXPECT_GE(b->stats().at("cmap/pose_estimates").samples_received, 1u);
}

TEST(DdsTransport, DropsAPeerThatLeaves) {
  auto a = Open(0, 151), b = Open(1, 151);
  ASSERT_TRUE(a && b);
  ASSERT_TRUE(WaitFor([&] { return b->LiveRobots().size() == 2; }));
  a.reset();
  EXPECT_TRUE(WaitFor([&] { return b->LiveRobots() == std::vector<RobotId>{1}; }, 4.0));
  a = Open(0, 151);
  EXPECT_TRUE(WaitFor([&] { return b->LiveRobots().size() == 2; })) << "a rejoining peer is live";
}

TEST(DdsTransport, LateJoinerReceivesSeparators) {
  auto a = Open(0, 152);
  ASSERT_TRUE(a);
  SeparatorSample s;
  s.constraint.from = MakeKey(0, 4);
  s.constraint.to = MakeKey(2, 8);
  s.constraint.kind = ConstraintKind::kSeparator;
  s.constraint.information = Matrix6d::Identity() * 100.0;
  s.publisher = 0;
  a->PublishSeparator(s);
  auto b = Open(1, 152);
  ASSERT_TRUE(b);
  std::vector<SeparatorSample> got;
  ASSERT_TRUE(WaitFor([&] {
    for (auto& x : b->TakeSeparators()) got.push_back(x);
    return !got.empty();
  }));
  EXPECT_EQ(got[0].constraint.from, s.constraint.from);
  EXPECT_EQ(got[0].constraint.information(5, 5), 100.0);
}

TEST(DdsTransport, CountsAndDropsMalformedSamples) {
  const DdsOptions options = Loopback(153);
  auto b = Open(1, 153);
  ASSERT_TRUE(b);
  testing::RawParticipant bad(2, options);
  const TopicQos qos = PoseEstimatesQos(options);
  ASSERT_TRUE(bad.WaitForReaders<idl::PoseEstimatesPubSubType>(qos, 1, 5.0));
  idl::PoseEstimates good = ToIdl(Estimates(2, 3), 1);
  idl::PoseEstimates short_values = good;
  short_values.poses().resize(5);
  idl::PoseEstimates nan_values = good;
  nan_values.poses()[0] = std::numeric_limits<double>::quiet_NaN();
  idl::PoseEstimates forged = ToIdl(Estimates(0, 1), 1);  // robot 2 claiming to be robot 0
  ASSERT_TRUE(bad.Write<idl::PoseEstimatesPubSubType>(qos, short_values));
  ASSERT_TRUE(bad.Write<idl::PoseEstimatesPubSubType>(qos, nan_values));
  ASSERT_TRUE(bad.Write<idl::PoseEstimatesPubSubType>(qos, forged));
  ASSERT_TRUE(bad.Write<idl::PoseEstimatesPubSubType>(qos, good));
  // Samples of different instances (the forged one) may be taken in any
  // order, so wait for all four before counting.
  std::vector<consensus::Message> got;
  EXPECT_TRUE(WaitFor([&] {
    while (auto m = b->Receive()) got.push_back(std::move(*m));
    return b->samples_rejected() >= 3 && !got.empty();
  }));
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(std::get<consensus::PoseEstimates>(got[0]).values.size(), 3u);
  EXPECT_EQ(b->stats().at("cmap/pose_estimates").samples_rejected, 3u);
  EXPECT_EQ(b->samples_rejected(), 3u);
}

// A valid sample is accepted only from the participant of the robot it
// claims: an unnamed participant's is refused as unknown_writer.
TEST(DdsTransport, RefusesValidSamplesFromAParticipantNoPeerNames) {
  const DdsOptions options = Loopback(182);
  auto b = Open(1, 182);
  ASSERT_TRUE(b);
  testing::RawParticipant stranger(-1, options);
  const TopicQos qos = PoseEstimatesQos(options);
  ASSERT_TRUE(stranger.WaitForReaders<idl::PoseEstimatesPubSubType>(qos, 1, 5.0));
  ASSERT_TRUE(stranger.Write<idl::PoseEstimatesPubSubType>(qos, ToIdl(Estimates(2, 3), 1)));
  int received = 0;
  EXPECT_TRUE(WaitFor([&] {
    while (b->Receive()) ++received;
    return b->samples_rejected() >= 1;
  }));
  EXPECT_EQ(received, 0);
  EXPECT_EQ(b->rejections_by_reason().count("cmap/pose_estimates/unknown_writer"), 1u);
}

}  // namespace
}  // namespace cmap::peers

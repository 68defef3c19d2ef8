// DdsTransport under DDS Security, attacked: participants without a
// certificate, with one from another CA, revoked or expired, without
// permission for a topic, skipping access control, or holding one robot's
// certificate while naming itself after another. Each must neither read a
// peer's samples nor get one accepted. Loopback UDP, a domain per test.
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <thread>

#include "ConsensusPubSubTypes.h"
#include "dds_test_util.h"
#include "peers/dds/conversions.h"
#include "peers/dds/dds_transport.h"
#include "raw_participant.h"
#include "wait_for.h"
#include "security/keystore.h"
#include "test_paths.h"

namespace cmap::peers {
namespace {

using testing::WaitFor;

namespace fs = std::filesystem;
using testing::RawParticipant;

// How long an intruder is given to get through: discovery and a handshake
// take well under 1 s on loopback.
constexpr double kSettle_s = 3.0;
// How long a permitted participant may take to match, under a loaded CI
// machine's scheduling.
constexpr double kMatch_s = 20.0;

std::vector<std::string> PeerTopics() { return AllTopicNames(); }

using testing::Estimates;

class DdsSecurity : public ::testing::Test {
 protected:
  void SetUp() override {
    security::KeystoreOptions o;
    o.robots = {0, 1, 2};
    o.topics = PeerTopics();
    ASSERT_TRUE(security::CreateKeystore(keys, o).ok());
  }

  DdsOptions Options(int domain, const fs::path& keystore) const {
    DdsOptions o;
    o.domain_id = domain;
    o.loopback_only = true;
    o.keystore = keystore.string();
    return o;
  }

  // Robots 0 and 1, secured, once they see each other: a later count of
  // live robots then shows only what an intruder added.
  std::pair<std::unique_ptr<DdsTransport>, std::unique_ptr<DdsTransport>> OpenPair(int domain) {
    auto a = Open(0, domain);
    auto b = Open(1, domain);
    if (a && b) {
      EXPECT_TRUE(WaitFor([&] { return a->LiveRobots().size() == 2 && b->LiveRobots().size() == 2; }, kMatch_s));
    }
    return {std::move(a), std::move(b)};
  }

  std::unique_ptr<DdsTransport> Open(RobotId robot, int domain) {
    auto t = DdsTransport::Create(robot, {0, 1, 2}, Options(domain, keys));
    EXPECT_TRUE(t.ok()) << t.status().ToString();
    return t.ok() ? std::move(t).value() : nullptr;
  }

  // `intruder` writes robot 0's estimates to robot 1 and reads what robot 0
  // writes; true when it neither got one accepted nor read one.
  static bool LearnsAndSpoilsNothing(RawParticipant& intruder, DdsTransport& a, DdsTransport& b,
                                     RobotId claimed = 0) {
    const TopicQos qos = PoseEstimatesQos(DdsOptions{});
    intruder.Reader<idl::PoseEstimatesPubSubType>(qos);
    intruder.WaitForReaders<idl::PoseEstimatesPubSubType>(qos, 1, kSettle_s);
    intruder.Write<idl::PoseEstimatesPubSubType>(qos, ToIdl(Estimates(claimed), 1));
    a.Send(1, Estimates(0));
    const int read = intruder.CountSamples<idl::PoseEstimatesPubSubType, idl::PoseEstimates>(qos, 1.0);
    int accepted = 0;
    while (auto m = b.Receive()) {
      if (std::get<consensus::PoseEstimates>(*m).values[0].second.translation.x() == 0.0) ++accepted;  // Estimates(0)
    }
    EXPECT_EQ(read, 0) << "the intruder read robot 0's samples";
    EXPECT_LE(accepted, 1) << "only robot 0's own sample may be accepted";
    return read == 0 && accepted <= 1;
  }

  cmap::testing::ScratchDir scratch{"cmap_dds_security"};
  fs::path keys = scratch.path() / "keys";
};

TEST_F(DdsSecurity, SecuredPeersExchangeSamplesAndSeeEachOther) {
  auto a = Open(0, 186);
  auto b = Open(1, 186);
  ASSERT_TRUE(a && b);
  ASSERT_TRUE(WaitFor([&] { return b->LiveRobots().size() == 2 && a->LiveRobots().size() == 2; }, kMatch_s));
  int received = 0;
  ASSERT_TRUE(WaitFor([&] {
    a->Send(1, Estimates(0));
    while (b->Receive()) ++received;
    return received > 0;
  }, kMatch_s));
  EXPECT_EQ(b->samples_rejected(), 0u);
}

TEST_F(DdsSecurity, AParticipantWithoutACertificateIsInvisible) {
  auto [a, b] = OpenPair(187);
  ASSERT_TRUE(a && b);
  RawParticipant open(2, Options(187, ""));
  EXPECT_FALSE(open.WaitForReaders<idl::PoseEstimatesPubSubType>(PoseEstimatesQos(DdsOptions{}), 1, kSettle_s));
  EXPECT_TRUE(LearnsAndSpoilsNothing(open, *a, *b));
  EXPECT_EQ(b->LiveRobots().size(), 2u);
}

TEST_F(DdsSecurity, ACertificateOfAnotherCaIsRefusedAndCounted) {
  const fs::path other = scratch.path() / "other";
  security::KeystoreOptions o;
  o.robots = {2};
  o.topics = PeerTopics();
  ASSERT_TRUE(security::CreateKeystore(other, o).ok());
  auto [a, b] = OpenPair(188);
  ASSERT_TRUE(a && b);
  RawParticipant stranger(2, Options(188, other));
  EXPECT_TRUE(LearnsAndSpoilsNothing(stranger, *a, *b, 2));
  // The handshake fails at whichever peer it reached first.
  EXPECT_TRUE(WaitFor([&] { return (a->rejections_by_reason().count("dds/unauthenticated_participant") +
                                    b->rejections_by_reason().count("dds/unauthenticated_participant")) > 0; }, kMatch_s));
  EXPECT_EQ(b->LiveRobots().size(), 2u);
}

TEST_F(DdsSecurity, ARevokedCertificateIsRefused) {
  const fs::path before = scratch.path() / "before_revocation";
  fs::copy(keys, before, fs::copy_options::recursive);
  ASSERT_TRUE(security::RevokeEnclave(keys, 2).ok());
  auto [a, b] = OpenPair(189);
  ASSERT_TRUE(a && b);
  // Robot 2 still holds the keystore from before, whose CRL lacks it.
  RawParticipant revoked(2, Options(189, before));
  EXPECT_TRUE(LearnsAndSpoilsNothing(revoked, *a, *b, 2));
  EXPECT_TRUE(WaitFor([&] { return (a->rejections_by_reason().count("dds/unauthenticated_participant") +
                                    b->rejections_by_reason().count("dds/unauthenticated_participant")) > 0; }, kMatch_s));
  EXPECT_EQ(b->LiveRobots().size(), 2u);
  // And the revoked robot's own peer refuses to start, saying why.
  auto refused = DdsTransport::Create(2, {0, 1, 2}, Options(189, keys));
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("revoked"), std::string::npos) << refused.status().message();
}

TEST_F(DdsSecurity, AnExpiredCertificateCannotJoin) {
  const auto now = std::chrono::system_clock::now();
  ASSERT_TRUE(security::AddEnclave(keys, {2, PeerTopics(), PeerTopics(), now - std::chrono::hours(72),
                                          now - std::chrono::hours(24)}).ok());
  auto refused = DdsTransport::Create(2, {0, 1, 2}, Options(190, keys));
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("expired"), std::string::npos) << refused.status().message();
  // Not even a participant that skips the check joins: the plugins refuse it.
  EXPECT_THROW(RawParticipant(2, Options(190, keys)), std::runtime_error);
}

TEST_F(DdsSecurity, WithoutPermissionForATopicNeitherWriterNorReaderExists) {
  const auto now = std::chrono::system_clock::now();
  ASSERT_TRUE(security::AddEnclave(keys, {2, {"cmap/peer_status"}, {"cmap/peer_status"},
                                          now - std::chrono::hours(24), now + std::chrono::hours(24)}).ok());
  auto [a, b] = OpenPair(191);
  ASSERT_TRUE(a && b);
  RawParticipant limited(2, Options(191, keys));
  const TopicQos estimates = PoseEstimatesQos(DdsOptions{});
  EXPECT_EQ(limited.Writer<idl::PoseEstimatesPubSubType>(estimates), nullptr);
  EXPECT_EQ(limited.Reader<idl::PoseEstimatesPubSubType>(estimates), nullptr);
  EXPECT_NE(limited.Writer<idl::PeerStatusPubSubType>(PeerStatusQos(DdsOptions{})), nullptr);
  EXPECT_TRUE(LearnsAndSpoilsNothing(limited, *a, *b, 2));
}

TEST_F(DdsSecurity, AParticipantSkippingAccessControlIsRefused) {
  auto [a, b] = OpenPair(192);
  ASSERT_TRUE(a && b);
  // A valid certificate of robot 2, but no permissions document: it would
  // grant itself every topic.
  auto qos = MakeParticipantQos(2, Options(192, keys));
  auto& properties = qos.properties().properties();
  std::erase_if(properties, [](const auto& p) { return p.name().rfind("dds.sec.access", 0) == 0; });
  RawParticipant unchecked(qos, Options(192, ""));
  EXPECT_TRUE(LearnsAndSpoilsNothing(unchecked, *a, *b, 2));
  EXPECT_EQ(b->LiveRobots().size(), 2u);
}

TEST_F(DdsSecurity, ARobotNamingItselfAfterAnotherIsAnImpostor) {
  auto [a, b] = OpenPair(193);
  ASSERT_TRUE(a && b);
  // Robot 2's certificate and permissions, robot 0's participant name.
  auto qos = MakeParticipantQos(2, Options(193, keys));
  qos.name(ParticipantName(0));
  RawParticipant impostor(qos, Options(193, keys));
  const TopicQos estimates = PoseEstimatesQos(DdsOptions{});
  // Matched by both peers: it authenticated, its certificate being valid.
  ASSERT_TRUE(impostor.WaitForReaders<idl::PoseEstimatesPubSubType>(estimates, 2, kMatch_s));
  consensus::PoseEstimates forged = Estimates(0);
  forged.values[0].second = Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(9, 9, 9));
  EXPECT_TRUE(WaitFor([&] {
    impostor.Write<idl::PoseEstimatesPubSubType>(estimates, ToIdl(forged, 1));
    while (auto m = b->Receive()) {
      EXPECT_NE(std::get<consensus::PoseEstimates>(*m).values[0].second.translation.x(), 9);
    }
    return b->rejections_by_reason().count("cmap/pose_estimates/impostor") > 0;
  }, kMatch_s));
  EXPECT_EQ(b->LiveRobots().size(), 2u);
}

}  // namespace
}  // namespace cmap::peers

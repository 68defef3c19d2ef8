// Round trips plain -> IDL -> plain for every topic type on random samples,
// and rejection of each kind of malformed sample with a message naming the
// defect. No DDS entities: conversions are pure functions.
#include "peers/dds/conversions.h"
#include "peers/dds/dds_transport.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace cmap::peers {
namespace {

using ::testing::HasSubstr;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

ValidationContext Context() {
  ValidationContext c;
  c.self = 0;
  c.known_robots = {0, 1, 2};
  return c;
}

Pose3 RandomPose(std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return Pose3(q, Eigen::Vector3d(n(rng), n(rng), n(rng)) * 10.0);
}

consensus::Header Header(RobotId sender) {
  consensus::Header h;
  h.sender = sender;
  h.incarnation = 3;
  h.round = 7;
  h.phase = consensus::Phase::kPose;
  h.sweep = 11;
  return h;
}

void ExpectHeaderEq(const consensus::Header& a, const consensus::Header& b) {
  EXPECT_EQ(a.sender, b.sender);
  EXPECT_EQ(a.incarnation, b.incarnation);
  EXPECT_EQ(a.round, b.round);
  EXPECT_EQ(a.phase, b.phase);
  EXPECT_EQ(a.sweep, b.sweep);
}

void ExpectPoseNear(const Pose3& a, const Pose3& b) {
  EXPECT_LT(TranslationDistance(a, b), 1e-12) << a.translation.transpose() << " vs "
                                              << b.translation.transpose();
  EXPECT_LT(RotationAngle(a, b), 1e-9);
}

TEST(Conversions, EstimateMessagesRoundTrip) {
  std::mt19937 rng(42);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    consensus::RotationEstimates rot{Header(1), {}};
    consensus::PoseUpdates upd{Header(1), {}};
    consensus::PoseEstimates est{Header(2), {}};
    for (int i = 0; i < trial; ++i) {
      rot.values.emplace_back(MakeKey(1, i * 3), Eigen::Matrix3d::Random());
      upd.values.emplace_back(MakeKey(1, i), Vector6d::Random());
      est.values.emplace_back(MakeKey(2, 100 + i), RandomPose(rng));
    }
    auto rot2 = FromIdl(ToIdl(rot, 0), Context());
    auto upd2 = FromIdl(ToIdl(upd, idl::kBroadcast), Context());
    auto est2 = FromIdl(ToIdl(est, 0), Context());
    ASSERT_TRUE(rot2.ok() && upd2.ok() && est2.ok())
        << rot2.status().ToString() << upd2.status().ToString() << est2.status().ToString();
    ExpectHeaderEq(rot2->header, rot.header);
    ASSERT_EQ(rot2->values.size(), rot.values.size());
    ASSERT_EQ(est2->values.size(), est.values.size());
    for (std::size_t i = 0; i < rot.values.size(); ++i) {
      EXPECT_EQ(rot2->values[i].first, rot.values[i].first);
      EXPECT_EQ(rot2->values[i].second, rot.values[i].second);  // bit-exact
      EXPECT_EQ(upd2->values[i].second, upd.values[i].second);
      EXPECT_EQ(est2->values[i].first, est.values[i].first);
      ExpectPoseNear(est2->values[i].second, est.values[i].second);
    }
  }
}

TEST(Conversions, PeerStatusRoundTrip) {
  consensus::PeerStatus s;
  s.header = Header(2);
  s.header.phase = consensus::Phase::kDone;
  s.change = 1e-3;
  s.cost = 42.5;
  s.converged = true;
  s.num_poses = 16;
  s.num_separators = 9;
  s.neighbours = {{0, 4}, {1, 5}};
  auto out = FromIdl(ToIdl(s, idl::kBroadcast), Context());
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  ExpectHeaderEq(out->header, s.header);
  EXPECT_EQ(out->change, s.change);
  EXPECT_EQ(out->cost, s.cost);
  EXPECT_TRUE(out->converged);
  EXPECT_EQ(out->num_poses, 16u);
  EXPECT_EQ(out->num_separators, 9u);
  EXPECT_EQ(out->neighbours, s.neighbours);
}

SeparatorSample Separator(std::mt19937& rng) {
  SeparatorSample s;
  s.constraint.from = MakeKey(1, 17);
  s.constraint.to = MakeKey(2, 3);
  s.constraint.T_from_to = RandomPose(rng);
  Matrix6d a = Matrix6d::Random();
  s.constraint.information = a * a.transpose() + Matrix6d::Identity();
  s.constraint.kind = ConstraintKind::kSeparator;
  s.publisher = 2;
  s.origin = SeparatorOrigin::kMatching;
  s.score = 0.75f;
  return s;
}

TEST(Conversions, SeparatorRoundTrip) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const SeparatorSample s = Separator(rng);
    auto out = FromIdl(ToIdl(s), Context());
    ASSERT_TRUE(out.ok()) << out.status().ToString();
    EXPECT_EQ(out->constraint.from, s.constraint.from);
    EXPECT_EQ(out->constraint.to, s.constraint.to);
    ExpectPoseNear(out->constraint.T_from_to, s.constraint.T_from_to);
    EXPECT_LT((out->constraint.information - s.constraint.information).norm(), 1e-12);
    EXPECT_EQ(out->constraint.kind, ConstraintKind::kSeparator);
    EXPECT_EQ(out->publisher, 2);
    EXPECT_EQ(out->origin, SeparatorOrigin::kMatching);
    EXPECT_EQ(out->score, 0.75f);
  }
}

matching::LandmarkSummary Summary() {
  matching::LandmarkSummary s;
  s.robot_id = 1;
  s.keyframe_id = 1234567890123ull;
  s.stamp_s = 12.5;
  std::mt19937 rng(3);
  s.T_enu_keyframe = RandomPose(rng);
  s.descriptor_kind = matching::DescriptorKind::kFpfh33;
  for (int k = 0; k < 4; ++k) {
    s.keypoints_xyz.insert(s.keypoints_xyz.end(), {1.0f * k, 2.0f, -3.0f});
    for (int d = 0; d < 33; ++d) s.descriptors.push_back(d == k ? 1.0f : 0.0f);
  }
  return s;
}

// Map chunks and trajectories: map_conversions_test.cpp.
TEST(Conversions, LandmarkSummaryRoundTrip) {
  const matching::LandmarkSummary s = Summary();
  auto out = FromIdl(ToIdl(s), Context());
  ASSERT_TRUE(out.ok()) << out.status().ToString();
  EXPECT_EQ(out->robot_id, 1u);
  EXPECT_EQ(out->keyframe_id, s.keyframe_id);
  EXPECT_EQ(out->stamp_s, s.stamp_s);
  ExpectPoseNear(out->T_enu_keyframe, s.T_enu_keyframe);
  EXPECT_EQ(out->keypoints_xyz, s.keypoints_xyz);
  EXPECT_EQ(out->descriptor_kind, s.descriptor_kind);
  EXPECT_EQ(out->descriptors, s.descriptors);
}

// Each malformed estimate is refused with a message naming what is wrong.
TEST(Conversions, RejectsMalformedEstimates) {
  std::mt19937 rng(1);
  consensus::PoseEstimates est{Header(1), {{MakeKey(1, 0), RandomPose(rng)},
                                           {MakeKey(1, 1), RandomPose(rng)}}};
  const idl::PoseEstimates good = ToIdl(est, 0);
  ASSERT_TRUE(FromIdl(good, Context()).ok());

  auto reason = [](const idl::PoseEstimates& m) {
    return FromIdl(m, Context()).status().message();
  };
  idl::PoseEstimates m = good;
  m.poses().pop_back();
  EXPECT_THAT(reason(m), HasSubstr("13 values for 2 keys"));
  m = good;
  m.poses()[2] = kNaN;
  EXPECT_THAT(reason(m), HasSubstr("non-finite"));
  m = good;
  m.poses()[3] = 2.0;  // quaternion no longer unit
  EXPECT_THAT(reason(m), HasSubstr("key b0"));
  m = good;
  m.keys()[1] = MakeKey(2, 1);
  EXPECT_THAT(reason(m), HasSubstr("not a vertex of sender 1"));
  m = good;
  m.keys()[1] = m.keys()[0];
  EXPECT_THAT(reason(m), HasSubstr("appears twice"));
  m = good;
  m.sender(5);
  EXPECT_THAT(reason(m), HasSubstr("sender 5 is not a robot of this team"));
  m = good;
  m.sender(0);
  EXPECT_THAT(reason(m), HasSubstr("claims to be this robot"));
  m = good;
  m.header().phase(9);
  EXPECT_THAT(reason(m), HasSubstr("unknown phase 9"));
  m = good;
  m.header().incarnation(0);
  EXPECT_THAT(reason(m), HasSubstr("incarnation 0"));

  consensus::RotationEstimates rot{Header(1), {{MakeKey(1, 0), Eigen::Matrix3d::Identity()}}};
  idl::RotationEstimates r = ToIdl(rot, 0);
  r.rotations().push_back(1.0);
  EXPECT_THAT(FromIdl(r, Context()).status().message(), HasSubstr("expected 9 per key"));
}

TEST(Conversions, RejectsMalformedStatus) {
  consensus::PeerStatus s;
  s.header = Header(1);
  s.neighbours = {{2, 3}};
  idl::PeerStatus m = ToIdl(s, idl::kBroadcast);
  m.neighbour_separators().push_back(1);
  EXPECT_THAT(FromIdl(m, Context()).status().message(), HasSubstr("1 neighbour robots but 2"));
  m = ToIdl(s, idl::kBroadcast);
  m.cost(kNaN);
  EXPECT_THAT(FromIdl(m, Context()).status().message(), HasSubstr("cost nan"));
  m = ToIdl(s, idl::kBroadcast);
  m.neighbour_robots()[0] = 1;
  EXPECT_THAT(FromIdl(m, Context()).status().message(), HasSubstr("is the sender"));
}

consensus::CoarseContribution Coarse() {
  std::mt19937 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  consensus::CoarseContribution c;
  c.header = Header(1);
  c.header.phase = consensus::Phase::kRefine;
  c.pinned = {MakeKey(1, 0)};
  Matrix6d H;
  for (int i = 0; i < 36; ++i) H(i / 6, i % 6) = n(rng);
  c.hessian = {{MakeKey(1, 0), MakeKey(1, 0), H}, {MakeKey(1, 5), MakeKey(2, 0), H.transpose()},
               {MakeKey(2, 0), MakeKey(2, 0), H}};
  Vector6d g;
  for (int i = 0; i < 6; ++i) g(i) = n(rng);
  c.gradient = {{MakeKey(1, 0), g}, {MakeKey(2, 0), -g}};
  return c;
}

TEST(Conversions, CoarseContributionRoundTrips) {
  const consensus::CoarseContribution c = Coarse();
  const idl::CoarseContributions m = ToIdl(c, idl::kBroadcast);
  auto back = FromIdl(m, Context());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectHeaderEq(back->header, c.header);
  EXPECT_EQ(back->pinned, c.pinned);
  ASSERT_EQ(back->hessian.size(), c.hessian.size());
  for (std::size_t i = 0; i < c.hessian.size(); ++i) {
    EXPECT_EQ(back->hessian[i].row, c.hessian[i].row);
    EXPECT_EQ(back->hessian[i].col, c.hessian[i].col);
    EXPECT_EQ(back->hessian[i].H, c.hessian[i].H) << i;  // exact: doubles travel unchanged
  }
  ASSERT_EQ(back->gradient.size(), 2u);
  EXPECT_EQ(back->gradient[1].first, MakeKey(2, 0));
  EXPECT_EQ(back->gradient[1].second, c.gradient[1].second);
}

TEST(Conversions, RejectsMalformedCoarseContributions) {
  const idl::CoarseContributions good = ToIdl(Coarse(), idl::kBroadcast);
  auto reason = [](const idl::CoarseContributions& m) { return FromIdl(m, Context()).status().message(); };
  idl::CoarseContributions m = good;
  m.hessian().pop_back();
  EXPECT_THAT(reason(m), HasSubstr("107 hessian values"));
  m = good;
  m.gradient()[3] = kNaN;
  EXPECT_THAT(reason(m), HasSubstr("non-finite"));
  m = good;
  m.block_rows()[1] = MakeKey(2, 0);  // off the diagonal, without the sender
  m.block_cols()[1] = MakeKey(2, 3);
  EXPECT_THAT(reason(m), HasSubstr("without the sender"));
  m = good;
  m.block_rows()[1] = MakeKey(2, 0);  // below the diagonal
  m.block_cols()[1] = MakeKey(1, 5);
  EXPECT_THAT(reason(m), HasSubstr("below the diagonal"));
  m = good;
  m.gradient_keys()[1] = MakeKey(7, 0);
  EXPECT_THAT(reason(m), HasSubstr("not a robot of this team"));
  m = good;
  m.pinned()[0] = MakeKey(2, 0);
  EXPECT_THAT(reason(m), HasSubstr("not the sender's"));
  m = good;
  m.gradient_keys()[1] = m.gradient_keys()[0];
  EXPECT_THAT(reason(m), HasSubstr("appears twice"));
  m = good;
  m.header().phase(static_cast<std::uint8_t>(consensus::Phase::kPose));
  EXPECT_THAT(reason(m), HasSubstr("coarse contribution in phase pose"));
}

TEST(Conversions, RejectsMalformedSeparators) {
  std::mt19937 rng(5);
  const idl::SeparatorConstraint good = ToIdl(Separator(rng));
  auto reason = [](const idl::SeparatorConstraint& s) {
    return FromIdl(s, Context()).status().message();
  };
  idl::SeparatorConstraint s = good;
  s.information_upper()[20] = -50.0;  // last diagonal entry: indefinite
  EXPECT_THAT(reason(s), HasSubstr("information"));
  s = good;
  s.information_upper()[0] = kNaN;
  EXPECT_THAT(reason(s), HasSubstr("information"));
  s = good;
  s.to_robot(1);
  EXPECT_THAT(reason(s), HasSubstr("joins two poses of robot 1"));
  s = good;
  s.publisher(0);
  EXPECT_THAT(reason(s), HasSubstr("publisher 0 is neither end"));
  s = good;
  s.from_robot(40);
  EXPECT_THAT(reason(s), HasSubstr("from robot 40"));
  s = good;
  s.origin(0);
  EXPECT_THAT(reason(s), HasSubstr("origin 0"));
  s = good;
  s.T_from_to().translation_m()[1] = std::numeric_limits<double>::infinity();
  EXPECT_THAT(reason(s), HasSubstr("T_from_to"));
}

TEST(Conversions, RejectsMalformedLandmarks) {
  idl::LandmarkSummary s = ToIdl(Summary());
  s.descriptors().pop_back();
  EXPECT_FALSE(FromIdl(s, Context()).ok());
  s = ToIdl(Summary());
  s.descriptor_kind(77);
  EXPECT_FALSE(FromIdl(s, Context()).ok());
  s = ToIdl(Summary());
  s.keypoints_xyz()[0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(FromIdl(s, Context()).ok());
  s = ToIdl(Summary());
  s.robot(9);
  EXPECT_THAT(FromIdl(s, Context()).status().message(), HasSubstr("robot 9"));
  ValidationContext small = Context();
  small.max_summary_keypoints = static_cast<int>(Summary().num_keypoints()) - 1;
  EXPECT_THAT(FromIdl(ToIdl(Summary()), small).status().message(), HasSubstr("too_many_keypoints"));
  small.max_summary_keypoints += 1;
  EXPECT_TRUE(FromIdl(ToIdl(Summary()), small).ok());
}

OdometryChainSample Chain(RobotId robot, int n, std::mt19937& rng) {
  OdometryChainSample sample;
  sample.chain.robot = robot;
  sample.incarnation = 2;
  sample.publication = 5;
  for (int k = 0; k < n; ++k) sample.chain.keys.push_back(MakeKey(robot, 3 * k));
  for (int k = 1; k < n; ++k) {
    PoseConstraint step;
    step.from = sample.chain.keys[k - 1];
    step.to = sample.chain.keys[k];
    step.T_from_to = RandomPose(rng);
    step.information = Matrix6d::Identity() * (1.0 + k);
    sample.chain.steps.push_back(step);
  }
  return sample;
}

TEST(Conversions, OdometryChainRoundTrips) {
  std::mt19937 rng(3);
  const OdometryChainSample chain = Chain(1, 6, rng);
  auto back = FromIdl(ToIdl(chain), Context());
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->chain.keys, chain.chain.keys);
  EXPECT_EQ(back->incarnation, 2u);
  EXPECT_EQ(back->publication, 5u);
  ASSERT_EQ(back->chain.steps.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(back->chain.steps[i].to, chain.chain.steps[i].to);
    ExpectPoseNear(back->chain.steps[i].T_from_to, chain.chain.steps[i].T_from_to);
    EXPECT_EQ(back->chain.steps[i].information, chain.chain.steps[i].information);
  }
  EXPECT_EQ(DdsTransport::AsReceived(back->chain).steps[2].T_from_to.translation,
            back->chain.steps[2].T_from_to.translation) << "the wire form is a fixed point";
}

TEST(Conversions, RejectsMalformedOdometryChains) {
  std::mt19937 rng(4);
  auto reason = [](const idl::OdometryChain& c) { return FromIdl(c, Context()).status().message(); };
  idl::OdometryChain unknown = ToIdl(Chain(1, 4, rng));
  unknown.robot(7);
  EXPECT_THAT(reason(unknown), HasSubstr("unknown_robot"));
  idl::OdometryChain foreign = ToIdl(Chain(1, 4, rng));
  foreign.keys()[1] = MakeKey(2, 1);
  EXPECT_THAT(reason(foreign), HasSubstr("invalid_chain"));
  idl::OdometryChain skipping = ToIdl(Chain(1, 4, rng));
  skipping.steps()[0].to_key(skipping.keys()[2]);
  EXPECT_THAT(reason(skipping), HasSubstr("consecutive"));
  idl::OdometryChain indefinite = ToIdl(Chain(1, 4, rng));
  indefinite.steps()[1].information_upper()[0] = -1.0;
  EXPECT_THAT(reason(indefinite), HasSubstr("invalid_chain"));
  idl::OdometryChain nan = ToIdl(Chain(1, 4, rng));
  nan.steps()[1].T_from_to().translation_m()[0] = kNaN;
  EXPECT_THAT(reason(nan), HasSubstr("invalid_pose"));
  idl::OdometryChain too_many = ToIdl(Chain(1, 4, rng));
  for (int k = 0; k < 4; ++k) too_many.steps().push_back(too_many.steps()[0]);
  EXPECT_THAT(reason(too_many), HasSubstr("too_many_keys"));
  idl::OdometryChain zero = ToIdl(Chain(1, 4, rng));
  zero.incarnation(0);
  EXPECT_THAT(reason(zero), HasSubstr("incarnation 0"));
}

TEST(Conversions, EmptyTeamAcceptsAnyEncodableRobot) {
  ValidationContext c;
  c.self = 0;
  EXPECT_TRUE(c.IsKnown(51));
  EXPECT_FALSE(c.IsKnown(52));
  EXPECT_FALSE(c.IsKnown(-1));
}

}  // namespace
}  // namespace cmap::peers

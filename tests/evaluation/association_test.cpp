#include "evaluation/association.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "synthetic_trajectories.h"

namespace cmap {
namespace {

using ::cmap::testing::Stamps;
using ::testing::HasSubstr;

std::vector<std::pair<std::size_t, std::size_t>> IndexPairs(const Association& association) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (const auto& p : association.pairs) out.emplace_back(p.gt_index, p.est_index);
  return out;
}

using Pairs = std::vector<std::pair<std::size_t, std::size_t>>;

TEST(Associate, IdenticalStampsMatchOneToOne) {
  const Trajectory t = Stamps({0.0, 0.1, 0.2, 0.3});
  const auto a = Associate(t, t, 0.01);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(IndexPairs(*a), (Pairs{{0, 0}, {1, 1}, {2, 2}, {3, 3}}));
  for (const auto& p : a->pairs) EXPECT_EQ(p.dt_s, 0.0);
}

TEST(Associate, JitteredStampsKeepTheirOffset) {
  const Trajectory gt = Stamps({10.0, 10.1, 10.2, 10.3});
  const Trajectory est = Stamps({10.004, 10.097, 10.2099, 10.3});
  const auto a = Associate(gt, est, 0.01);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  ASSERT_EQ(IndexPairs(*a), (Pairs{{0, 0}, {1, 1}, {2, 2}, {3, 3}}));
  EXPECT_NEAR(a->pairs[0].dt_s, 0.004, 1e-9);
  EXPECT_NEAR(a->pairs[1].dt_s, -0.003, 1e-9);
  EXPECT_NEAR(a->pairs[2].dt_s, 0.0099, 1e-9);
}

TEST(Associate, MissingAndLateStampsAreSkipped) {
  // gt pose 1 has no estimate; estimate 2 is 20 ms late; estimate 4 lies
  // beyond the end of the ground truth.
  const Trajectory gt = Stamps({0.0, 0.1, 0.2, 0.3, 0.4});
  const Trajectory est = Stamps({0.0, 0.2, 0.32, 0.4, 0.6});
  const auto a = Associate(gt, est, 0.01);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  EXPECT_EQ(IndexPairs(*a), (Pairs{{0, 0}, {2, 1}, {4, 3}}));
}

TEST(Associate, DenseEstimateKeepsOnlyTheClosestPerGroundTruthPose) {
  const Trajectory gt = Stamps({1.0, 2.0});
  const Trajectory est = Stamps({0.995, 1.002, 1.003, 1.009, 2.0, 2.0});
  const auto a = Associate(gt, est, 0.01);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  // 1.002 displaces 0.995; of the duplicate stamps 2.0 the earlier one wins.
  EXPECT_EQ(IndexPairs(*a), (Pairs{{0, 1}, {1, 4}}));
}

TEST(Associate, NearestGroundTruthWinsAndTiesGoEarlier) {
  const auto a = Associate(Stamps({0.0, 0.016, 0.04}), Stamps({0.01, 0.027}), 0.02);
  ASSERT_TRUE(a.ok()) << a.status().ToString();
  // 0.01 is nearer 0.016 than 0.0. 0.027 is also nearest 0.016, which a closer
  // estimate holds; as in evo it does not fall back to 0.04, 13 ms away.
  EXPECT_EQ(IndexPairs(*a), (Pairs{{1, 0}}));
  // Binary-exact stamps, so the tie is a real one.
  const auto tie = Associate(Stamps({0.0, 0.5}), Stamps({0.25}), 0.25);
  ASSERT_TRUE(tie.ok()) << tie.status().ToString();
  EXPECT_EQ(IndexPairs(*tie), (Pairs{{0, 0}}));
}

TEST(Associate, EmptyInputsAreNamed) {
  const Trajectory some = Stamps({0.0});
  auto a = Associate({}, some, 0.01);
  EXPECT_EQ(a.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(a.status().message(), HasSubstr("ground truth trajectory is empty"));
  a = Associate(some, {}, 0.01);
  EXPECT_THAT(a.status().message(), HasSubstr("estimate trajectory is empty"));
}

TEST(Associate, DisjointClocksGiveBothRanges) {
  // Estimate stamped in nanoseconds against ground truth in seconds.
  const auto a = Associate(Stamps({1.0, 2.0}), Stamps({1e9, 2e9}), 0.01);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.status().code(), StatusCode::kInvalidArgument);
  EXPECT_THAT(a.status().message(), HasSubstr("[1.000000, 2.000000] s"));
  EXPECT_THAT(a.status().message(), HasSubstr("[1000000000.000000, 2000000000.000000] s"));
}

TEST(Associate, RejectsDecreasingStampsAndBadTolerance) {
  const auto a = Associate(Stamps({0.0, 0.2, 0.1}), Stamps({0.0}), 0.01);
  EXPECT_THAT(a.status().message(), HasSubstr("ground truth stamps decrease at pose 2"));
  EXPECT_FALSE(Associate(Stamps({0.0}), Stamps({0.0}), -0.1).ok());
  EXPECT_FALSE(Associate(Stamps({0.0}), Stamps({0.0}), std::nan("")).ok());
  EXPECT_TRUE(Associate(Stamps({0.0}), Stamps({0.0}), 0.0).ok());
}

}  // namespace
}  // namespace cmap

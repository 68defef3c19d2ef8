#include "outliers/separator_filter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>

#include "outliers/synthetic_team.h"

namespace cmap::outliers {
namespace {

using Keys = std::pair<Key, Key>;

struct TwoRobots {
  testing::SyntheticRobot a, b;
  std::vector<PoseConstraint> inliers, outliers;
};

// Robots 0 and 1 drive 60 poses each near one another; 12 true separators
// (each found by one of the two robots) and 6 random ones.
TwoRobots MakePair(unsigned seed) {
  std::mt19937 rng(seed);
  const testing::Noise noise;
  TwoRobots t;
  t.a = testing::MakeRobot(0, 60, Pose3::Identity(), noise, rng);
  t.b = testing::MakeRobot(1, 60, Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(2, 1, 0)), noise, rng);
  for (int n = 0; n < 12; ++n) {
    PoseConstraint c = testing::MakeSeparator(t.a, 3 + 4 * n, t.b, 50 - 4 * n, false, noise, rng);
    t.inliers.push_back(n % 2 ? testing::Reversed(c) : c);
  }
  for (int n = 0; n < 6; ++n) t.outliers.push_back(testing::MakeSeparator(t.a, 5 + 8 * n, t.b, 7 * n + 2, true, noise, rng));
  return t;
}

std::set<Keys> Unordered(const std::vector<PoseConstraint>& list) {
  std::set<Keys> out;
  for (const auto& c : list) out.insert({std::min(c.from, c.to), std::max(c.from, c.to)});
  return out;
}

// At p = 0.95 a pair of true separators fails the test one time in twenty
// (66 pairs here; seed 6 has 10 such, and PCM keeps 8 of 12), and each
// failure can cost the clique one. At 0.99, about one pair in a hundred.
PcmOptions Options() {
  PcmOptions options;
  options.probability = 0.99;
  return options;
}

// Every kept separator is a true one, and at most two of the twelve true
// ones are lost.
void ExpectTheTrueOnes(const std::vector<PoseConstraint>& kept, const TwoRobots& t) {
  const std::set<Keys> inliers = Unordered(t.inliers);
  for (const Keys& k : Unordered(kept)) EXPECT_TRUE(inliers.count(k)) << KeyToString(k.first) << "->" << KeyToString(k.second);
  EXPECT_GE(kept.size(), 10u);
}

// A filter for `self`, fed its own chain, the other's (as received) and
// the separators in the given order.
SeparatorFilter FilterFor(RobotId self, const TwoRobots& t, const std::vector<PoseConstraint>& separators) {
  auto filter = SeparatorFilter::Create(self, Options());
  EXPECT_TRUE(filter.ok());
  EXPECT_TRUE(filter->SetChain(ExtractChain(0, t.a.graph)).ok());
  EXPECT_TRUE(filter->SetChain(ExtractChain(1, t.b.graph)).ok());
  for (const auto& c : separators) EXPECT_TRUE(*filter->AddCandidate(c));
  return std::move(*filter);
}

TEST(SeparatorFilter, BothRobotsOfAPairKeepTheSameSetAndRejectTheOutliers) {
  const TwoRobots t = MakePair(5);
  std::vector<PoseConstraint> all = t.inliers;
  all.insert(all.end(), t.outliers.begin(), t.outliers.end());
  std::vector<PoseConstraint> shuffled = all;
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937(9));
  SeparatorFilter on_a = FilterFor(0, t, all);
  SeparatorFilter on_b = FilterFor(1, t, shuffled);
  const auto da = on_a.Update(), db = on_b.Update();
  EXPECT_TRUE(da.withdraw.empty());
  EXPECT_EQ(Unordered(da.admit), Unordered(db.admit)) << "the two robots must agree";
  ExpectTheTrueOnes(da.admit, t);
  const auto pairs = on_a.Pairs();
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].candidates, 18);
  EXPECT_EQ(pairs[0].kept, static_cast<int>(da.admit.size()));
  EXPECT_EQ(pairs[0].rejected.size(), 18u - da.admit.size());
  for (const auto& v : pairs[0].rejected) EXPECT_EQ(v.verdict, Verdict::kInconsistent);
}

TEST(SeparatorFilter, CandidatesWaitForTheOtherRobotsChain) {
  const TwoRobots t = MakePair(6);
  auto filter = SeparatorFilter::Create(0, Options());
  ASSERT_TRUE(filter.ok());
  ASSERT_TRUE(filter->SetChain(ExtractChain(0, t.a.graph)).ok());
  for (const auto& c : t.inliers) ASSERT_TRUE(filter->AddCandidate(c).ok());
  EXPECT_TRUE(filter->Update().admit.empty());
  EXPECT_EQ(filter->num_waiting(), 12);
  EXPECT_FALSE(filter->Pairs()[0].chain_known);
  ASSERT_TRUE(filter->SetChain(ExtractChain(1, t.b.graph)).ok());
  ExpectTheTrueOnes(filter->Update().admit, t);
  EXPECT_EQ(filter->num_waiting(), 0);
  EXPECT_TRUE(filter->Update().admit.empty()) << "nothing changed, nothing to rerun";
}

// A false separator admitted while it was alone is withdrawn once the true
// ones arrive; the same measurement received twice is one candidate.
TEST(SeparatorFilter, ALaterRunWithdrawsWhatItNoLongerKeeps) {
  const TwoRobots t = MakePair(7);
  SeparatorFilter filter = FilterFor(0, t, {t.outliers[0]});
  const auto first = filter.Update();
  ASSERT_EQ(first.admit.size(), 1u) << "a lone separator is its own maximum clique";
  for (const auto& c : t.inliers) ASSERT_TRUE(filter.AddCandidate(c).ok());
  EXPECT_FALSE(*filter.AddCandidate(t.inliers[0])) << "the same measurement again";
  const auto second = filter.Update();
  EXPECT_EQ(Unordered(second.withdraw), Unordered({t.outliers[0]}));
  ExpectTheTrueOnes(second.admit, t);
}

// Two copies of one measurement that differ in the last digits (each robot
// of a g2o folder holds one): one takes part, the same one on both robots
// whichever arrived first. The other robot's own measurement of the same
// vertex pair, in the other direction, is a candidate of its own.
TEST(SeparatorFilter, OfTwoCopiesOfAMeasurementBothRobotsUseTheSameOne) {
  const TwoRobots t = MakePair(8);
  PoseConstraint copy = t.inliers[0];
  copy.T_from_to.translation.x() += 1e-9;
  PoseConstraint other_view = testing::Reversed(t.inliers[2]);
  other_view.T_from_to = other_view.T_from_to * ExpSE3((Vector6d() << 0.02, 0, 0, 0, 0, 0.001).finished());
  std::vector<PoseConstraint> one = t.inliers, two = t.inliers;
  one.push_back(copy);
  one.push_back(other_view);
  two.insert(two.begin(), copy);
  two.push_back(other_view);
  SeparatorFilter on_a = FilterFor(0, t, one);
  SeparatorFilter on_b = FilterFor(1, t, two);
  const auto da = on_a.Update(), db = on_b.Update();
  EXPECT_EQ(on_a.Pairs()[0].candidates, 13);
  EXPECT_EQ(on_a.Pairs()[0].duplicates, 1);
  EXPECT_EQ(on_b.Pairs()[0].duplicates, 1);
  EXPECT_GE(da.admit.size(), 11u);
  std::vector<PoseConstraint> a = da.admit, b = db.admit;
  auto order = [](const PoseConstraint& x, const PoseConstraint& y) { return std::tie(x.from, x.to) < std::tie(y.from, y.to); };
  std::sort(a.begin(), a.end(), order);
  std::sort(b.begin(), b.end(), order);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].from, b[i].from);
    EXPECT_EQ(a[i].to, b[i].to);
    EXPECT_EQ(a[i].T_from_to.translation, b[i].T_from_to.translation) << "bit for bit";
  }
}

TEST(SeparatorFilter, RefusesBadChainsAndSeparatorsNotOfThisRobot) {
  const TwoRobots t = MakePair(9);
  auto filter = SeparatorFilter::Create(0, Options());
  ASSERT_TRUE(filter.ok());
  TrajectoryChain skipping = ExtractChain(1, t.b.graph);
  skipping.steps[3].to = skipping.keys[6];
  EXPECT_NE(filter->SetChain(skipping).message().find("consecutive"), std::string::npos);
  TrajectoryChain indefinite = ExtractChain(1, t.b.graph);
  indefinite.steps[2].information(0, 0) = -1.0;
  EXPECT_FALSE(filter->SetChain(indefinite).ok());
  TrajectoryChain foreign = ExtractChain(1, t.b.graph);
  foreign.robot = 2;
  EXPECT_NE(filter->SetChain(foreign).message().find("not its own"), std::string::npos);
  PoseConstraint elsewhere = t.inliers[0];
  elsewhere.from = MakeKey(2, 1);
  elsewhere.to = MakeKey(3, 1);
  EXPECT_FALSE(filter->AddCandidate(elsewhere).ok());
  EXPECT_TRUE(filter->Pairs().empty()) << "nothing was taken in";
}

}  // namespace
}  // namespace cmap::outliers

#include "outliers/pcm.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "outliers/synthetic_team.h"

namespace cmap::outliers {
namespace {

using testing::MakeRobot;
using testing::MakeSeparator;
using testing::Noise;

struct Scene {
  testing::SyntheticRobot a, b;
  std::vector<PoseConstraint> separators;  // inliers first
  int inliers = 0;
};

Scene MakeScene(unsigned seed, int inliers, int outliers) {
  std::mt19937 rng(seed);
  const Noise noise;
  Scene s{MakeRobot(0, 30, Pose3::Identity(), noise, rng), MakeRobot(1, 30, testing::RandomPose(rng, 4.0), noise, rng),
          {}, inliers};
  std::uniform_int_distribution<int> vertex(0, 29);
  for (int n = 0; n < inliers + outliers; ++n) {
    s.separators.push_back(MakeSeparator(s.a, vertex(rng), s.b, vertex(rng), n >= inliers, noise, rng));
  }
  return s;
}

std::set<std::pair<Key, Key>> KeptKeys(const PcmResult& r) {
  std::set<std::pair<Key, Key>> kept;
  for (const auto& c : r.Kept()) kept.insert({c.from, c.to});
  return kept;
}

// At p = 0.99 a pair of true inliers fails the test 1 % of the time, and
// each failure can cost the clique one inlier.
PcmOptions AtP99() {
  PcmOptions o;
  o.probability = 0.99;
  return o;
}

PcmResult RunPcm(const Scene& s, const std::vector<PoseConstraint>& separators, bool swap = false,
              const PcmOptions& options = AtP99()) {
  const auto a = *OdometryChain::Build(s.a.graph);
  const auto b = *OdometryChain::Build(s.b.graph);
  auto r = swap ? SeparatorConsistency(1, b, 0, a, separators, options)
                : SeparatorConsistency(0, a, 1, b, separators, options);
  EXPECT_TRUE(r.ok()) << r.status().ToString();
  return *r;
}

TEST(SeparatorConsistency, KeepsTheInliersAndRejectsRandomOutliers) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const Scene s = MakeScene(seed, 12, 12);
    const PcmResult r = RunPcm(s, s.separators);
    EXPECT_TRUE(r.exact);
    std::set<std::pair<Key, Key>> inliers;
    for (int n = 0; n < s.inliers; ++n) inliers.insert({s.separators[n].from, s.separators[n].to});
    const auto kept = KeptKeys(r);
    int inliers_kept = 0;
    for (const auto& k : kept) inliers_kept += inliers.count(k);
    EXPECT_GE(inliers_kept, 10) << "seed " << seed;
    EXPECT_EQ(static_cast<int>(kept.size()), inliers_kept) << "an outlier was kept, seed " << seed;
    EXPECT_EQ(r.kept + r.inconsistent + r.invalid, 24);
    for (const auto& v : r.verdicts) {
      if (v.verdict == Verdict::kKept) {
        EXPECT_GE(v.consistent_with, static_cast<int>(kept.size()) - 1);
      }
    }
  }
}

TEST(SeparatorConsistency, APerturbedSeparatorIsRejected) {
  Scene s = MakeScene(5, 10, 0);
  // 2 m and 0.6 rad: far beyond the separators' 0.1 m / 0.01 rad and the
  // segments' drift (odometry 0.05 m / 0.01 rad a step).
  s.separators[4].T_from_to = s.separators[4].T_from_to * ExpSE3((Vector6d() << 2.0, 0, 0, 0, 0, 0.6).finished());
  const PcmResult r = RunPcm(s, s.separators);
  EXPECT_EQ(KeptKeys(r).count({s.separators[4].from, s.separators[4].to}), 0u);
  EXPECT_EQ(r.inconsistent, 1);
}

TEST(SeparatorConsistency, SameSetWhateverTheOrderOrTheRobotRunningIt) {
  const Scene s = MakeScene(6, 15, 15);
  const PcmResult reference = RunPcm(s, s.separators);
  std::vector<PoseConstraint> shuffled = s.separators;
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    std::shuffle(shuffled.begin(), shuffled.end(), rng);
    // Robot b holds some of them the other way round.
    std::vector<PoseConstraint> as_b = shuffled;
    for (size_t n = 0; n < as_b.size(); n += 2) as_b[n] = testing::Reversed(as_b[n]);
    EXPECT_EQ(KeptKeys(RunPcm(s, shuffled, /*swap=*/true)), KeptKeys(reference));
    const PcmResult flipped = RunPcm(s, as_b, /*swap=*/true);
    std::set<std::pair<Key, Key>> normalised;
    for (const auto& c : flipped.Kept()) normalised.insert({std::min(c.from, c.to), std::max(c.from, c.to)});
    EXPECT_EQ(normalised, KeptKeys(reference));
  }
}

TEST(SeparatorConsistency, BadSeparatorsGetNamedVerdictsNotErrors) {
  Scene s = MakeScene(8, 8, 0);
  std::vector<PoseConstraint> bad = s.separators;
  bad[0].information(3, 3) = -1.0;                      // indefinite
  bad[1].information = Matrix6d::Zero();                // singular
  bad[2].to = MakeKey(1, 500);                          // no such vertex
  bad[3].to = MakeKey(2, 3);                            // robot 2 is not in this pair
  bad[4].T_from_to.translation.x() = std::nan("");      // not finite
  const PcmResult r = RunPcm(s, bad);
  auto verdict_of = [&](const PoseConstraint& c) {
    for (const auto& v : r.verdicts)
      if (v.measurement.from == c.from && v.measurement.to == c.to && v.measurement.information == c.information)
        return v.verdict;
    return Verdict::kKept;
  };
  EXPECT_EQ(verdict_of(bad[0]), Verdict::kInvalidCovariance);
  EXPECT_EQ(verdict_of(bad[1]), Verdict::kInvalidCovariance);
  EXPECT_EQ(verdict_of(bad[2]), Verdict::kUnknownVertex);
  EXPECT_EQ(verdict_of(bad[3]), Verdict::kWrongRobots);
  EXPECT_EQ(verdict_of(bad[4]), Verdict::kInvalidPose);
  EXPECT_EQ(r.invalid, 5);
  EXPECT_EQ(r.kept, 3);
  PcmOptions wrong;
  wrong.probability = 1.5;
  const auto chain = *OdometryChain::Build(s.a.graph);
  EXPECT_FALSE(SeparatorConsistency(0, chain, 1, chain, s.separators, wrong).ok());
}

TEST(LoopClosureConsistency, TestsOneRobotAgainstItsOwnOdometry) {
  std::mt19937 rng(9);
  const Noise noise;
  auto robot = MakeRobot(0, 60, Pose3::Identity(), noise, rng);
  std::vector<PoseConstraint> closures;
  std::uniform_int_distribution<int> vertex(0, 59);
  for (int n = 0; n < 16; ++n) {
    int i = vertex(rng), j = vertex(rng);
    while (std::abs(i - j) < 2) j = vertex(rng);
    auto c = MakeSeparator(robot, i, robot, j, /*outlier=*/n >= 10, noise, rng);
    ASSERT_TRUE(robot.graph.AddConstraint(c).ok());
    closures.push_back(c);
  }
  auto r = LoopClosureConsistency(0, robot.graph, AtP99());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->verdicts.size(), 16u);
  std::set<std::pair<Key, Key>> outliers;
  for (int n = 10; n < 16; ++n) outliers.insert({closures[n].from, closures[n].to});
  int outliers_kept = 0;
  for (const auto& c : r->Kept()) outliers_kept += outliers.count({c.from, c.to});
  EXPECT_EQ(outliers_kept, 0);
  EXPECT_GE(r->kept, 9);
}

}  // namespace
}  // namespace cmap::outliers

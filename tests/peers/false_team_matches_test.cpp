// DrawFalseTeamMatches: false separators that look like matches (level, a few metres, the
// given information) between keyframes that lie far apart, drawn deterministically.
#include "peers/peer/false_team_matches.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace cmap::peers {
namespace {

// `n` keyframes of `robot` every 5 m along x from `x0`, at height `z`.
std::vector<KeyframePose> Line(RobotId robot, int n, double x0, double z = 0.0) {
  std::vector<KeyframePose> out;
  for (int i = 0; i < n; ++i) out.push_back({MakeKey(robot, i), Pose3(Eigen::Quaterniond::Identity(), {x0 + 5.0 * i, 0, z})});
  return out;
}

Pose3 PoseOf(const std::vector<KeyframePose>& keyframes, Key key) {
  for (const KeyframePose& k : keyframes)
    if (k.key == key) return k.T_team_keyframe;
  ADD_FAILURE() << "no keyframe " << key;
  return {};
}

TEST(DrawFalseTeamMatches, PairsFarKeyframesByALevelPlausiblePose) {
  const auto own = Line(1, 30, 0.0), others = Line(2, 30, 0.0, 1.0);
  Matrix6d information = TypicalMatchInformation();
  information(0, 0) = 123.0;
  const auto drawn = DrawFalseTeamMatches(20, 7, own, others, information, 40.0);
  ASSERT_EQ(drawn.size(), 20u);
  std::set<std::pair<Key, Key>> pairs;
  for (const PoseConstraint& c : drawn) {
    EXPECT_EQ(KeyRobot(c.from), 2);
    EXPECT_EQ(KeyRobot(c.to), 1);
    EXPECT_GE(TranslationDistance(PoseOf(own, c.to), PoseOf(others, c.from)), 40.0);
    EXPECT_TRUE(pairs.emplace(c.from, c.to).second) << "a pair drawn twice";
    EXPECT_EQ(c.kind, ConstraintKind::kSeparator);
    EXPECT_TRUE(c.information == information);
    const Eigen::Vector3d t = c.T_from_to.translation;
    EXPECT_GE(t.head<2>().norm(), 1.0);
    EXPECT_LE(t.head<2>().norm(), 8.0);
    EXPECT_LE(std::abs(t.z()), 0.3);
    // Level: the rotation turns about z only.
    EXPECT_NEAR((c.T_from_to.R() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-12);
  }
}

TEST(DrawFalseTeamMatches, TheSameSeedDrawsTheSameMatchesInAnyOrderOfKeyframes) {
  const auto own = Line(1, 30, 0.0), others = Line(3, 30, 0.0);
  const auto a = DrawFalseTeamMatches(10, 42, own, others, TypicalMatchInformation());
  const auto b = DrawFalseTeamMatches(10, 42, own, others, TypicalMatchInformation());
  const auto c = DrawFalseTeamMatches(10, 43, own, others, TypicalMatchInformation());
  const auto reversed = DrawFalseTeamMatches(10, 42, {own.rbegin(), own.rend()}, {others.rbegin(), others.rend()},
                                             TypicalMatchInformation());
  ASSERT_EQ(reversed.size(), a.size());
  ASSERT_EQ(a.size(), 10u);
  ASSERT_EQ(b.size(), a.size());
  bool differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].from, b[i].from);
    EXPECT_EQ(a[i].to, b[i].to);
    EXPECT_TRUE(a[i].T_from_to.translation == b[i].T_from_to.translation);
    EXPECT_EQ(a[i].from, reversed[i].from) << "the keyframes' order changed the draw";
    EXPECT_EQ(a[i].to, reversed[i].to);
    differs |= a[i].from != c[i].from || a[i].to != c[i].to;
  }
  EXPECT_TRUE(differs) << "another seed drew the same pairs";
}

TEST(DrawFalseTeamMatches, DrawsFewerWhenTooFewPairsLieFarApart) {
  // Only own keyframe 0 (x = 0) and the other's last (x = 45) are 45 m apart; the rest nearer.
  const auto own = Line(1, 1, 0.0), others = Line(2, 10, 0.0);
  const auto drawn = DrawFalseTeamMatches(5, 1, own, others, TypicalMatchInformation(), 44.0);
  ASSERT_EQ(drawn.size(), 1u);
  EXPECT_EQ(drawn[0].from, MakeKey(2, 9));
  EXPECT_TRUE(DrawFalseTeamMatches(0, 1, own, others, TypicalMatchInformation()).empty());
  EXPECT_TRUE(DrawFalseTeamMatches(5, 1, {}, others, TypicalMatchInformation()).empty());
  EXPECT_TRUE(DrawFalseTeamMatches(5, 1, own, {}, TypicalMatchInformation()).empty());
}

}  // namespace
}  // namespace cmap::peers

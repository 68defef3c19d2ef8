#include "consensus/ordering.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

namespace cmap::consensus {
namespace {

using ::testing::ElementsAre;
using ::testing::IsEmpty;
using ::testing::UnorderedElementsAre;

// Both robots report the same count, as agents do.
void Link(Adjacency* adjacency, RobotId a, RobotId b, int separators) {
  (*adjacency)[a][b] = separators;
  (*adjacency)[b][a] = separators;
}

bool Adjacent(const Adjacency& adjacency, RobotId a, RobotId b) {
  const auto row = adjacency.find(a);
  return row != adjacency.end() && row->second.count(b) && row->second.at(b) > 0;
}

TEST(Ordering, MostSeparatorsFirstAndTiesGoToTheHigherId) {
  Adjacency adjacency;
  Link(&adjacency, 0, 1, 2);
  Link(&adjacency, 0, 2, 5);
  Link(&adjacency, 0, 3, 2);  // ties with robot 1
  Link(&adjacency, 2, 4, 1);  // reaches the sequence only through robot 2
  const Schedule s = ComputeSchedule({0, 1, 2, 3, 4}, adjacency, true);
  EXPECT_THAT(s.sequence, ElementsAre(0, 2, 3, 1, 4));
  EXPECT_THAT(s.gauge_holders, ElementsAre(0));
}

// A robot's count is over every robot already placed: after 0, 1 and 2,
// robot 3 has 2 + 1 separators into the sequence and robot 4 has 2, so 3
// goes first (counted against any one placed robot they would tie, and 4
// would go first).
TEST(Ordering, CountsSeparatorsIntoEveryRobotAlreadyPlaced) {
  Adjacency adjacency;
  Link(&adjacency, 0, 1, 3);
  Link(&adjacency, 0, 2, 1);
  Link(&adjacency, 3, 1, 2);
  Link(&adjacency, 3, 2, 1);
  Link(&adjacency, 4, 1, 2);
  const Schedule s = ComputeSchedule({0, 1, 2, 3, 4}, adjacency, true);
  EXPECT_THAT(s.sequence, ElementsAre(0, 1, 2, 3, 4));
}

TEST(Ordering, TheLowestLiveRobotHoldsTheGaugeAndTheDeadAreLeftOut) {
  Adjacency adjacency;
  Link(&adjacency, 0, 1, 3);
  Link(&adjacency, 1, 2, 1);
  Link(&adjacency, 2, 3, 4);
  const Schedule s = ComputeSchedule({1, 2, 3}, adjacency, false);
  EXPECT_THAT(s.sequence, ElementsAre(1, 2, 3));
  EXPECT_THAT(s.gauge_holders, ElementsAre(1));
  EXPECT_FALSE(s.colour.count(0));
}

TEST(Ordering, EachConnectedComponentStartsAtItsLowestRobotAndHoldsItsOwnGauge) {
  Adjacency adjacency;
  Link(&adjacency, 3, 5, 1);
  Link(&adjacency, 1, 2, 1);
  // Robot 4 has no separator at all: a component of its own.
  const Schedule s = ComputeSchedule({1, 2, 3, 4, 5}, adjacency, false);
  EXPECT_THAT(s.sequence, ElementsAre(1, 2, 3, 5, 4));
  EXPECT_THAT(s.gauge_holders, UnorderedElementsAre(1, 3, 4));
  // Gauge holders of different components may solve together.
  EXPECT_EQ(s.colour.at(1), 0);
  EXPECT_EQ(s.colour.at(3), 0);
  EXPECT_EQ(s.colour.at(4), 0);
  EXPECT_EQ(s.num_colours, 2);
}

// A chain 0-1-2-3 that loses robot 1 falls apart into {0} and {2, 3}: each
// part needs a holder, the lowest of it. A separator reported by one side
// only still connects.
TEST(Ordering, GaugeHoldersAreTheLowestRobotOfEachPartLeft) {
  Adjacency adjacency;
  Link(&adjacency, 0, 1, 2);
  Link(&adjacency, 1, 2, 2);
  Link(&adjacency, 2, 3, 1);
  EXPECT_THAT(GaugeHolders({0, 1, 2, 3}, adjacency), ElementsAre(0));
  EXPECT_THAT(GaugeHolders({0, 2, 3}, adjacency), ElementsAre(0, 2));
  EXPECT_THAT(GaugeHolders({0, 3}, adjacency), ElementsAre(0, 3));
  Adjacency one_sided;
  one_sided[4][2] = 1;
  EXPECT_THAT(GaugeHolders({2, 4}, one_sided), ElementsAre(2));
  EXPECT_THAT(GaugeHolders({}, adjacency), IsEmpty());
  // The schedule's holders are the same set.
  EXPECT_EQ(ComputeSchedule({0, 2, 3}, adjacency, false).gauge_holders, GaugeHolders({0, 2, 3}, adjacency));
}

TEST(Ordering, SequentialModeGivesEveryRobotItsPosition) {
  Adjacency adjacency;
  Link(&adjacency, 0, 1, 1);
  Link(&adjacency, 0, 2, 1);
  Link(&adjacency, 0, 3, 1);
  const Schedule s = ComputeSchedule({0, 1, 2, 3}, adjacency, true);
  ASSERT_EQ(s.sequence.size(), 4u);
  for (std::size_t i = 0; i < s.sequence.size(); ++i)
    EXPECT_EQ(s.colour.at(s.sequence[i]), static_cast<int>(i));
  EXPECT_EQ(s.num_colours, 4);
}

// A star: the leaves share no separator, so they all update in one sweep.
TEST(Ordering, RobotsThatShareNoSeparatorShareAColour) {
  Adjacency adjacency;
  Link(&adjacency, 0, 1, 1);
  Link(&adjacency, 0, 2, 3);
  Link(&adjacency, 0, 3, 2);
  const Schedule s = ComputeSchedule({0, 1, 2, 3}, adjacency, false);
  EXPECT_EQ(s.colour.at(0), 0);
  for (RobotId leaf : {1, 2, 3}) EXPECT_EQ(s.colour.at(leaf), 1) << leaf;
  EXPECT_EQ(s.num_colours, 2);
}

TEST(Ordering, DegenerateInputs) {
  const Schedule none = ComputeSchedule({}, {}, false);
  EXPECT_THAT(none.sequence, IsEmpty());
  EXPECT_THAT(none.gauge_holders, IsEmpty());
  EXPECT_EQ(none.num_colours, 0);

  const Schedule alone = ComputeSchedule({7}, {}, false);
  EXPECT_THAT(alone.sequence, ElementsAre(7));
  EXPECT_THAT(alone.gauge_holders, ElementsAre(7));
  EXPECT_EQ(alone.colour.at(7), 0);
  EXPECT_EQ(alone.num_colours, 1);

  // Zero counts are no separators.
  Adjacency zeros;
  Link(&zeros, 0, 1, 0);
  EXPECT_THAT(ComputeSchedule({0, 1}, zeros, false).gauge_holders, ElementsAre(0, 1));
}

// What the solver relies on, on random teams: the sequence is the live set,
// neighbours never share a colour (they would solve against stale values of
// each other), every robot but a gauge holder has a neighbour of lower
// colour, and the schedule depends only on its inputs.
TEST(Ordering, ColouringInvariantsOnRandomTeams) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 12);
    std::set<RobotId> live;
    for (RobotId r = 0; r < n; ++r)
      if (rng() % 5 != 0) live.insert(r);
    Adjacency adjacency;
    for (RobotId a = 0; a < n; ++a)
      for (RobotId b = a + 1; b < n; ++b)
        if (rng() % 3 == 0) Link(&adjacency, a, b, 1 + static_cast<int>(rng() % 4));
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Schedule s = ComputeSchedule(live, adjacency, false);
    EXPECT_EQ(std::set<RobotId>(s.sequence.begin(), s.sequence.end()), live);
    EXPECT_EQ(s.sequence.size(), live.size());
    for (RobotId a : live) {
      bool lower_neighbour = false;
      for (RobotId b : live) {
        if (a == b || !Adjacent(adjacency, a, b)) continue;
        EXPECT_NE(s.colour.at(a), s.colour.at(b)) << a << " and " << b;
        lower_neighbour |= s.colour.at(b) < s.colour.at(a);
      }
      EXPECT_TRUE(s.gauge_holders.count(a) || lower_neighbour) << a;
      EXPECT_LT(s.colour.at(a), s.num_colours);
    }
    const Schedule again = ComputeSchedule(live, adjacency, false);
    EXPECT_EQ(again.sequence, s.sequence);
    EXPECT_EQ(again.colour, s.colour);
  }
}

}  // namespace
}  // namespace cmap::consensus

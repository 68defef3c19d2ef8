#include "outliers/max_clique.h"

#include <gtest/gtest.h>

#include <random>

namespace cmap::outliers {
namespace {

Adjacency RandomGraph(int n, double density, std::mt19937& rng) {
  std::bernoulli_distribution edge(density);
  Adjacency adj(n, std::vector<bool>(n, false));
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) adj[i][j] = adj[j][i] = edge(rng);
  return adj;
}

// The size of a maximum clique by trying every subset.
int BruteForceCliqueSize(const Adjacency& adj) {
  const int n = static_cast<int>(adj.size());
  int best = 0;
  for (std::uint32_t mask = 0; mask < (1u << n); ++mask) {
    std::vector<int> members;
    for (int i = 0; i < n; ++i) if (mask & (1u << i)) members.push_back(i);
    if (static_cast<int>(members.size()) > best && IsClique(adj, members)) best = static_cast<int>(members.size());
  }
  return best;
}

TEST(MaximumClique, ExactSearchMatchesBruteForce) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 120; ++trial) {
    const int n = 1 + trial % 14;
    const double density = 0.15 + 0.7 * ((trial * 7) % 10) / 10.0;
    const Adjacency adj = RandomGraph(n, density, rng);
    const CliqueResult r = MaximumClique(adj);
    EXPECT_TRUE(r.exact);
    EXPECT_TRUE(IsClique(adj, r.members));
    EXPECT_EQ(static_cast<int>(r.members.size()), BruteForceCliqueSize(adj)) << "trial " << trial;
  }
}

TEST(MaximumClique, GreedyReturnsACliqueAndFindsAPlantedOne) {
  std::mt19937 rng(12);
  Adjacency adj = RandomGraph(200, 0.05, rng);
  const std::vector<int> planted = {3, 17, 40, 41, 77, 90, 120, 150, 151, 199};
  for (int a : planted) for (int b : planted) if (a != b) adj[a][b] = true;
  const CliqueResult greedy = GreedyClique(adj);
  EXPECT_TRUE(IsClique(adj, greedy.members));
  EXPECT_EQ(greedy.members, planted);
  CliqueOptions heuristic_only;
  heuristic_only.exact_max_vertices = 100;  // 200 vertices: above the switch
  const CliqueResult above = MaximumClique(adj, heuristic_only);
  EXPECT_FALSE(above.exact);
  EXPECT_EQ(above.members, planted);
  const CliqueResult exact = MaximumClique(adj);
  EXPECT_TRUE(exact.exact);
  EXPECT_EQ(exact.members, planted);
}

TEST(MaximumClique, ABudgetStopsTheSearchWithAValidClique) {
  std::mt19937 rng(13);
  const Adjacency adj = RandomGraph(120, 0.5, rng);
  CliqueOptions tight;
  tight.max_branch_nodes = 50;
  const CliqueResult r = MaximumClique(adj, tight);
  EXPECT_FALSE(r.exact);
  EXPECT_TRUE(IsClique(adj, r.members));
  EXPECT_GE(r.members.size(), GreedyClique(adj).members.size());
  EXPECT_LE(r.branch_nodes, 51);
}

TEST(MaximumClique, SameGraphSameClique) {
  std::mt19937 rng(14);
  const Adjacency adj = RandomGraph(60, 0.6, rng);
  const CliqueResult first = MaximumClique(adj);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(MaximumClique(adj).members, first.members);
  EXPECT_TRUE(MaximumClique(Adjacency{}).members.empty());
  EXPECT_EQ(MaximumClique(Adjacency{{false}}).members, std::vector<int>{0});
}

}  // namespace
}  // namespace cmap::outliers

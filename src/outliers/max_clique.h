// Maximum cliques of the small undirected graphs PCM builds (one vertex per
// measurement of a robot pair, one edge per consistent pair).
//
// Exact up to a size limit: branch and bound with greedy-colouring bounds
// (Tomita & Seki's MCQ, 2003), the incumbent seeded with the greedy
// heuristic below. The switch to the heuristic is at
// CliqueOptions::exact_max_vertices (graphs with more vertices get only the
// heuristic) and at CliqueOptions::max_branch_nodes (an exact search that
// expands more nodes stops there and returns the best clique found so far,
// which is at least the heuristic's). `exact` in the result says whether the
// clique is proven maximum.
//
// Heuristic: for every vertex v (by decreasing degree) whose degree can
// still beat the incumbent, grow a clique from v by repeatedly adding the
// candidate of highest degree (Pattabiraman et al. 2015, as Mangelson's PCM
// uses), keeping the largest.
//
// Deterministic: vertex orders break ties by index, budgets count nodes (not
// time), so the same graph gives the same clique on every machine. Among
// several maximum cliques the one returned depends only on the indices.
//
// Thread-safe (no shared state).
#pragma once

#include <cstdint>
#include <vector>

namespace cmap::outliers {

// Symmetric adjacency of n vertices; adjacency[i][i] is ignored.
using Adjacency = std::vector<std::vector<bool>>;

struct CliqueOptions {
  int exact_max_vertices = 500;
  std::int64_t max_branch_nodes = 2'000'000;
};

struct CliqueResult {
  std::vector<int> members;  // ascending vertex indices
  bool exact = false;        // proven maximum
  std::int64_t branch_nodes = 0;
};

CliqueResult MaximumClique(const Adjacency& adjacency, const CliqueOptions& options = {});

// The heuristic alone (members ascending, exact = false unless the graph
// is empty).
CliqueResult GreedyClique(const Adjacency& adjacency);

// True when every two members are adjacent.
bool IsClique(const Adjacency& adjacency, const std::vector<int>& members);

}  // namespace cmap::outliers

#include "outliers/max_clique.h"

#include <algorithm>
#include <numeric>

namespace cmap::outliers {
namespace {

std::vector<int> Degrees(const Adjacency& adj) {
  const int n = static_cast<int>(adj.size());
  std::vector<int> degree(n, 0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) degree[i] += (i != j && adj[i][j]) ? 1 : 0;
  return degree;
}

// Vertices by decreasing degree, ties by increasing index.
std::vector<int> ByDegree(const std::vector<int>& degree) {
  std::vector<int> order(degree.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return degree[a] > degree[b]; });
  return order;
}

// Grows one clique from `seed`, taking the highest-degree candidate each time.
std::vector<int> GrowFrom(const Adjacency& adj, const std::vector<int>& order, int seed) {
  std::vector<int> clique{seed};
  std::vector<int> candidates;
  for (int v : order) if (v != seed && adj[seed][v]) candidates.push_back(v);
  while (!candidates.empty()) {
    const int pick = candidates.front();  // `order` is by degree, so the first is the highest
    clique.push_back(pick);
    std::vector<int> next;
    for (int v : candidates) if (v != pick && adj[pick][v]) next.push_back(v);
    candidates = std::move(next);
  }
  return clique;
}

// MCQ: branch and bound over candidate sets ordered by greedy colour classes.
class MaxCliqueSearch {
 public:
  MaxCliqueSearch(const Adjacency& adj, std::int64_t budget, std::vector<int> incumbent)
      : adj_(adj), budget_(budget), best_(std::move(incumbent)) {}

  void Run(const std::vector<int>& order) {
    std::vector<int> colours;
    std::vector<int> sorted = order;
    ColourSort(&sorted, &colours);
    Expand(sorted, colours);
  }
  const std::vector<int>& best() const { return best_; }
  bool complete() const { return !stopped_; }
  std::int64_t nodes() const { return nodes_; }

 private:
  // Reorders `p` by colour class (greedy sequential colouring in the given
  // order) and gives each vertex its class number: a clique in p[0..i] has at
  // most colours[i] members.
  void ColourSort(std::vector<int>* p, std::vector<int>* colours) const {
    std::vector<std::vector<int>> classes;
    for (int v : *p) {
      size_t k = 0;
      for (; k < classes.size(); ++k) {
        bool conflict = false;
        for (int u : classes[k]) if (adj_[u][v]) { conflict = true; break; }
        if (!conflict) break;
      }
      if (k == classes.size()) classes.emplace_back();
      classes[k].push_back(v);
    }
    p->clear();
    colours->clear();
    for (size_t k = 0; k < classes.size(); ++k) {
      for (int v : classes[k]) {
        p->push_back(v);
        colours->push_back(static_cast<int>(k) + 1);
      }
    }
  }

  void Expand(std::vector<int> p, std::vector<int> colours) {
    while (!p.empty()) {
      if (stopped_) return;
      if (++nodes_ > budget_) {
        stopped_ = true;
        return;
      }
      if (current_.size() + colours.back() <= best_.size()) return;
      const int v = p.back();
      current_.push_back(v);
      std::vector<int> next;
      for (size_t i = 0; i + 1 < p.size(); ++i) if (adj_[v][p[i]]) next.push_back(p[i]);
      if (next.empty()) {
        if (current_.size() > best_.size()) best_ = current_;
      } else {
        std::vector<int> next_colours;
        ColourSort(&next, &next_colours);
        Expand(next, next_colours);
      }
      current_.pop_back();
      p.pop_back();
      colours.pop_back();
    }
  }

  const Adjacency& adj_;
  std::int64_t budget_;
  std::int64_t nodes_ = 0;
  bool stopped_ = false;
  std::vector<int> current_;
  std::vector<int> best_;
};

}  // namespace

bool IsClique(const Adjacency& adjacency, const std::vector<int>& members) {
  for (size_t a = 0; a < members.size(); ++a)
    for (size_t b = a + 1; b < members.size(); ++b)
      if (!adjacency[members[a]][members[b]]) return false;
  return true;
}

CliqueResult GreedyClique(const Adjacency& adjacency) {
  CliqueResult result;
  result.exact = adjacency.empty();
  const std::vector<int> degree = Degrees(adjacency);
  const std::vector<int> order = ByDegree(degree);
  for (int seed : order) {
    if (degree[seed] + 1 <= static_cast<int>(result.members.size())) break;  // sorted: none later can win
    std::vector<int> clique = GrowFrom(adjacency, order, seed);
    if (clique.size() > result.members.size()) result.members = std::move(clique);
  }
  std::sort(result.members.begin(), result.members.end());
  return result;
}

CliqueResult MaximumClique(const Adjacency& adjacency, const CliqueOptions& options) {
  CliqueResult greedy = GreedyClique(adjacency);
  if (adjacency.empty() || static_cast<int>(adjacency.size()) > options.exact_max_vertices) return greedy;
  // Colouring in decreasing degree order (Welsh-Powell) gives few colours,
  // hence tight bounds; MCQ then expands the highest colours first.
  const std::vector<int> order = ByDegree(Degrees(adjacency));
  MaxCliqueSearch search(adjacency, options.max_branch_nodes, greedy.members);
  search.Run(order);
  CliqueResult result;
  result.members = search.best();
  std::sort(result.members.begin(), result.members.end());
  result.exact = search.complete();
  result.branch_nodes = search.nodes();
  return result;
}

}  // namespace cmap::outliers

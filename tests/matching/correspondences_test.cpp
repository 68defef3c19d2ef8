#include "matching/correspondences.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "synthetic_clouds.h"

namespace cmap::matching {
namespace {

DescriptorRows Rows(const std::vector<float>& data, int dim) {
  return {data.data(), static_cast<int>(data.size()) / dim, dim};
}

TEST(NearestRowsBothWays, FindsExactNearestRows) {
  std::mt19937 rng(5);
  std::vector<float> a, b;
  for (int i = 0; i < 40; ++i) {
    const auto d = testing::RandomDescriptor(33, rng);
    a.insert(a.end(), d.begin(), d.end());
  }
  for (int j = 0; j < 60; ++j) {
    const auto d = testing::RandomDescriptor(33, rng);
    b.insert(b.end(), d.begin(), d.end());
  }
  std::vector<NearestRow> a_to_b, b_to_a;
  NearestRowsBothWays(Rows(a, 33), Rows(b, 33), &a_to_b, &b_to_a);
  ASSERT_EQ(a_to_b.size(), 40u);
  ASSERT_EQ(b_to_a.size(), 60u);
  for (int i = 0; i < 40; ++i) {
    double best = 1e9;
    int best_j = -1;
    for (int j = 0; j < 60; ++j) {
      double d2 = 0.0;
      for (int k = 0; k < 33; ++k) d2 += std::pow(a[33 * i + k] - b[33 * j + k], 2);
      if (d2 < best) best = d2, best_j = j;
    }
    EXPECT_EQ(a_to_b[i].index, best_j);
    EXPECT_NEAR(a_to_b[i].distance, std::sqrt(best), 1e-4);
  }
}

// Scan rows s0, s1 and landmark rows l0: s0 -> l0 (distance 0.1) and s1 -> l0
// (distance 0.05): l0's best is s1, so only (s1, l0) is mutual.
TEST(SelectCorrespondences, MutualCheckKeepsOnlyPairsThatChooseEachOther) {
  const std::vector<NearestRow> scan_to_map = {{0, 0.1f}, {0, 0.05f}};
  const std::vector<NearestRow> map_to_scan = {{1, 0.05f}};
  CorrespondenceOptions options;
  options.max_descriptor_distance = 1.0;
  const std::vector<Correspondence> mutual =
      SelectCorrespondences(scan_to_map, map_to_scan, options);
  ASSERT_EQ(mutual.size(), 1u);
  EXPECT_EQ(mutual[0].source, 1);
  EXPECT_EQ(mutual[0].target, 0);

  options.mutual_check = false;
  EXPECT_EQ(SelectCorrespondences(scan_to_map, map_to_scan, options).size(), 2u);
  options.max_descriptor_distance = 0.07;
  EXPECT_EQ(SelectCorrespondences(scan_to_map, map_to_scan, options).size(), 1u);
}

TEST(MatchDescriptors, RecoversAPermutationWithNoise) {
  std::mt19937 rng(6);
  std::normal_distribution<float> noise(0.0f, 0.003f);
  std::vector<float> scan, map;
  const std::vector<int> permutation = {3, 0, 4, 1, 2};
  std::vector<std::vector<float>> rows;
  for (int i = 0; i < 5; ++i) rows.push_back(testing::RandomDescriptor(33, rng));
  for (int i = 0; i < 5; ++i) scan.insert(scan.end(), rows[i].begin(), rows[i].end());
  for (int j : permutation) {
    for (float v : rows[j]) map.push_back(v + noise(rng));
  }
  const std::vector<Correspondence> pairs =
      MatchDescriptors(Rows(scan, 33), Rows(map, 33), CorrespondenceOptions{});
  ASSERT_EQ(pairs.size(), 5u);
  for (const Correspondence& c : pairs) EXPECT_EQ(permutation[c.target], c.source);
}

TEST(MatchDescriptors, EmptySidesGiveNoPairs) {
  const std::vector<float> one(33, 0.1f);
  EXPECT_TRUE(MatchDescriptors({nullptr, 0, 33}, Rows(one, 33), {}).empty());
  EXPECT_TRUE(MatchDescriptors(Rows(one, 33), {nullptr, 0, 33}, {}).empty());
}

}  // namespace
}  // namespace cmap::matching

#include "matching/landmark_store.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/so3.h"
#include "synthetic_clouds.h"

namespace cmap::matching {
namespace {

LandmarkSummary Summary(std::uint32_t robot, std::uint64_t keyframe, const Pose3& T_enu_keyframe,
                        const std::vector<Eigen::Vector3f>& keypoints,
                        const std::vector<std::vector<float>>& descriptors) {
  FeatureSet features;
  features.kind = DescriptorKind::kFpfh33;
  features.keypoints = keypoints;
  for (const auto& d : descriptors)
    features.descriptors.insert(features.descriptors.end(), d.begin(), d.end());
  return MakeLandmarkSummary(robot, keyframe, 0.0, T_enu_keyframe, features);
}

TEST(LandmarkStore, SkipsANearLandmarkOfTheSameRobotWithASimilarDescriptor) {
  std::mt19937 rng(1);
  const std::vector<float> a = testing::RandomDescriptor(33, rng);
  const std::vector<float> b = testing::RandomDescriptor(33, rng);
  LandmarkStoreOptions options;
  options.dedup_radius_m = 0.5;
  options.dedup_max_descriptor_distance = 0.05;
  LandmarkStore store(options);
  ASSERT_TRUE(store.Insert(Summary(1, 0, Pose3::Identity(), {{0, 0, 0}}, {a})).ok());

  // Same descriptor 0.2 m away (a revisit): merged. Same descriptor 5 m away, or a
  // different descriptor at the same place: added.
  const StatusOr<InsertStats> stats = store.Insert(
      Summary(1, 4, Pose3::Identity(), {{0.2f, 0, 0}, {5, 0, 0}, {0, 0, 0}}, {a, a, b}));
  ASSERT_TRUE(stats.ok()) << stats.status().ToString();
  EXPECT_EQ(stats->merged, 1);
  EXPECT_EQ(stats->added, 2);
  EXPECT_EQ(store.size(), 3);
  EXPECT_EQ(store.landmark(1).keyframe, (KeyframeId{1, 4}));
}

// Another robot's landmark at the same place with the same descriptor is kept:
// whichever robot's summary came first, each robot's places stay its own.
TEST(LandmarkStore, KeepsAnotherRobotsLandmarkAtTheSamePlace) {
  std::mt19937 rng(3);
  const std::vector<float> a = testing::RandomDescriptor(33, rng);
  LandmarkStoreOptions options;
  options.dedup_radius_m = 0.5;
  options.dedup_max_descriptor_distance = 0.05;
  for (const bool own_first : {true, false}) {
    LandmarkStore store(options);
    const LandmarkSummary own = Summary(0, 1, Pose3::Identity(), {{0, 0, 0}}, {a});
    const LandmarkSummary other = Summary(2, 7, Pose3::Identity(), {{0.1f, 0, 0}}, {a});
    ASSERT_TRUE(store.Insert(own_first ? own : other).ok());
    const StatusOr<InsertStats> stats = store.Insert(own_first ? other : own);
    ASSERT_TRUE(stats.ok()) << stats.status().ToString();
    EXPECT_EQ(stats->merged, 0);
    EXPECT_EQ(store.size(), 2);
    EXPECT_EQ(store.QueryWindow(Eigen::Vector3d::Zero(), 1.0, DescriptorKind::kFpfh33).size(), 2u);
  }
}

TEST(LandmarkStore, ResentSummaryDoesNotGrowTheStore) {
  std::mt19937 rng(2);
  std::vector<Eigen::Vector3f> points;
  std::vector<std::vector<float>> descriptors;
  for (int i = 0; i < 50; ++i) {
    points.push_back({static_cast<float>(i), 0, 0});
    descriptors.push_back(testing::RandomDescriptor(33, rng));
  }
  LandmarkStore store(LandmarkStoreOptions{});
  const LandmarkSummary summary = Summary(2, 9, Pose3::Identity(), points, descriptors);
  ASSERT_TRUE(store.Insert(summary).ok());
  const StatusOr<InsertStats> again = store.Insert(summary);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->added, 0);
  EXPECT_EQ(again->merged, 50);
  EXPECT_EQ(store.size(), 50);
}

TEST(LandmarkStore, WindowQueryMatchesBruteForce) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-200.0f, 200.0f);
  std::vector<Eigen::Vector3f> points;
  std::vector<std::vector<float>> descriptors;
  for (int i = 0; i < 2000; ++i) {
    points.push_back({u(rng), u(rng), 0.05f * u(rng)});
    descriptors.push_back(testing::RandomDescriptor(33, rng));
  }
  LandmarkStoreOptions options;
  options.index_cell_size_m = 7.0;
  LandmarkStore store(options);
  const Pose3 T_enu_keyframe(Eigen::Matrix3d(ExpSO3({0.1, -0.2, 0.8})),
                             Eigen::Vector3d(10, -20, 1));
  ASSERT_TRUE(store.Insert(Summary(0, 0, T_enu_keyframe, points, descriptors)).ok());
  ASSERT_EQ(store.size(), 2000);
  for (const double radius : {0.5, 12.0, 60.0, 1e4}) {
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::Vector3d center(u(rng), u(rng), 0.0);
      std::vector<int> expected;
      for (int i = 0; i < store.size(); ++i) {
        if ((store.landmark(i).position_in_enu - center).norm() <= radius) expected.push_back(i);
      }
      EXPECT_EQ(store.QueryWindow(center, radius, DescriptorKind::kFpfh33), expected)
          << "radius " << radius;
    }
  }
  EXPECT_TRUE(store.QueryWindow({0, 0, 0}, 1e4, DescriptorKind::kShotColor1344).empty());
  EXPECT_TRUE(store.QueryWindow({0, 0, 0}, -1.0, DescriptorKind::kFpfh33).empty());
  EXPECT_TRUE(store.QueryWindow({0, 0, 0}, std::nan(""), DescriptorKind::kFpfh33).empty());
}

TEST(LandmarkStore, KeyframePoseUpdateMovesItsLandmarksAndTheIndex) {
  std::mt19937 rng(4);
  LandmarkStore store(LandmarkStoreOptions{});
  ASSERT_TRUE(store
                  .Insert(Summary(0, 1, Pose3::Identity(), {{1, 0, 0}},
                                  {testing::RandomDescriptor(33, rng)}))
                  .ok());
  ASSERT_TRUE(store
                  .Insert(Summary(1, 1, Pose3::Identity(), {{0, 1, 0}},
                                  {testing::RandomDescriptor(33, rng)}))
                  .ok());
  const Pose3 moved(Eigen::Quaterniond::Identity(), Eigen::Vector3d(100, 0, 0));
  ASSERT_TRUE(store.UpdateKeyframePose({0, 1}, moved).ok());
  EXPECT_TRUE(store.landmark(0).position_in_enu.isApprox(Eigen::Vector3d(101, 0, 0)));
  EXPECT_TRUE(store.landmark(1).position_in_enu.isApprox(Eigen::Vector3d(0, 1, 0)));
  EXPECT_EQ(store.QueryWindow({101, 0, 0}, 1.0, DescriptorKind::kFpfh33), std::vector<int>{0});
  EXPECT_TRUE(store.QueryWindow({1, 0, 0}, 0.5, DescriptorKind::kFpfh33).empty());
  EXPECT_EQ(store.UpdateKeyframePose({7, 7}, moved).code(), StatusCode::kNotFound);
  ASSERT_NE(store.KeyframePose({0, 1}), nullptr);
  EXPECT_NEAR(store.KeyframePose({0, 1})->translation.x(), 100.0, 1e-12);
}

TEST(LandmarkStore, InvalidSummaryLeavesTheStoreUnchanged) {
  LandmarkStore store(LandmarkStoreOptions{});
  LandmarkSummary bad;
  bad.keypoints_xyz = {0, 0, 0};
  bad.descriptors = {1.0f};  // not 33 values
  EXPECT_EQ(store.Insert(bad).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(store.size(), 0);
  EXPECT_EQ(store.KeyframePose({0, 0}), nullptr);
}

}  // namespace
}  // namespace cmap::matching

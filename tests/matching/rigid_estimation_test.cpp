#include "matching/rigid_estimation.h"

#include <gtest/gtest.h>

#include "geometry/so3.h"

namespace cmap::matching {
namespace {

const Pose3 kTruth(Eigen::Matrix3d(ExpSO3({0.3, -0.5, 0.9})), Eigen::Vector3d(1.5, -2.0, 0.7));

std::vector<Eigen::Vector3d> RandomPoints(int n, std::mt19937_64& rng, double extent) {
  std::uniform_real_distribution<double> u(-extent, extent);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < n; ++i) points.emplace_back(u(rng), u(rng), u(rng));
  return points;
}

std::vector<Eigen::Vector3d> Transformed(const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : points) out.push_back(kTruth * p);
  return out;
}

TEST(EstimateRigidTransform, ExactCorrespondencesGiveTheExactTransform) {
  std::mt19937_64 rng(1);
  const auto source = RandomPoints(10, rng, 5.0);
  const StatusOr<Pose3> T = EstimateRigidTransform(source, Transformed(source));
  ASSERT_TRUE(T.ok()) << T.status().ToString();
  EXPECT_LT(RotationAngle(*T, kTruth), 1e-9);
  EXPECT_LT(TranslationDistance(*T, kTruth), 1e-9);
  // Three non-collinear pairs suffice.
  const std::vector<Eigen::Vector3d> three(source.begin(), source.begin() + 3);
  const StatusOr<Pose3> T3 = EstimateRigidTransform(three, Transformed(three));
  ASSERT_TRUE(T3.ok());
  EXPECT_LT(RotationAngle(*T3, kTruth), 1e-9);
}

TEST(EstimateRigidTransform, NeverReturnsAReflection) {
  std::mt19937_64 rng(2);
  const auto source = RandomPoints(6, rng, 1.0);
  std::vector<Eigen::Vector3d> mirrored;
  for (const auto& p : source) mirrored.emplace_back(-p.x(), p.y(), p.z());
  const StatusOr<Pose3> T = EstimateRigidTransform(source, mirrored);
  ASSERT_TRUE(T.ok());
  EXPECT_NEAR(T->R().determinant(), 1.0, 1e-9);
}

TEST(EstimateRigidTransform, DegenerateInputsAreErrors) {
  EXPECT_FALSE(EstimateRigidTransform({}, {}).ok());
  EXPECT_FALSE(EstimateRigidTransform({{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}, {1, 0, 0}}).ok());
  EXPECT_FALSE(
      EstimateRigidTransform({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}})
          .ok());  // collinear
  EXPECT_FALSE(EstimateRigidTransform({{0, 0, 0}}, {{0, 0, 0}, {1, 1, 1}}).ok());
}

TEST(Ransac, RecoversTheTransformWithEightyPercentOutliers) {
  std::mt19937_64 rng(3);
  const auto inliers = RandomPoints(20, rng, 20.0);
  std::vector<Eigen::Vector3d> source = inliers, target = Transformed(inliers);
  const auto junk_source = RandomPoints(80, rng, 20.0);
  const auto junk_target = RandomPoints(80, rng, 20.0);
  source.insert(source.end(), junk_source.begin(), junk_source.end());
  target.insert(target.end(), junk_target.begin(), junk_target.end());
  RansacOptions options;
  options.inlier_threshold_m = 0.2;
  std::mt19937_64 ransac_rng(42);
  const RansacResult result = EstimateRigidTransformRansac(source, target, options, ransac_rng);
  ASSERT_EQ(result.termination, RansacTermination::kConverged);
  EXPECT_LT(RotationAngle(result.T_target_source, kTruth), 1e-6);
  EXPECT_LT(TranslationDistance(result.T_target_source, kTruth), 1e-6);
  ASSERT_GE(result.inliers.size(), 20u);
  for (int i = 0; i < 20; ++i) EXPECT_EQ(result.inliers[i], i);
  EXPECT_LT(result.iterations, options.max_iterations);  // the adaptive stop fired
}

TEST(Ransac, SameSeedSameResult) {
  std::mt19937_64 rng(4);
  const auto source = RandomPoints(30, rng, 10.0);
  auto target = Transformed(source);
  for (int i = 0; i < 15; ++i) target[i] += Eigen::Vector3d(3, 0, 0);
  std::mt19937_64 a(9), b(9);
  const RansacResult ra = EstimateRigidTransformRansac(source, target, RansacOptions{}, a);
  const RansacResult rb = EstimateRigidTransformRansac(source, target, RansacOptions{}, b);
  EXPECT_EQ(ra.inliers, rb.inliers);
  EXPECT_EQ(ra.iterations, rb.iterations);
}

TEST(Ransac, TooFewPairsOrNoConsensusFailAsValues) {
  std::mt19937_64 rng(5);
  const RansacResult two =
      EstimateRigidTransformRansac({{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}, {1, 0, 0}}, {}, rng);
  EXPECT_EQ(two.termination, RansacTermination::kTooFewPairs);
  const auto source = RandomPoints(30, rng, 10.0);
  const auto target = RandomPoints(30, rng, 10.0);  // no common transform
  RansacOptions options;
  options.inlier_threshold_m = 0.05;
  options.min_inliers = 8;
  options.max_iterations = 2000;
  const RansacResult none = EstimateRigidTransformRansac(source, target, options, rng);
  EXPECT_EQ(none.termination, RansacTermination::kTooFewInliers);
}

}  // namespace
}  // namespace cmap::matching

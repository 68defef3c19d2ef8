#include "matching/icp.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "geometry/so3.h"
#include "matching/preprocess.h"
#include "box_scene_surface.h"
#include "synthetic_clouds.h"

namespace cmap::matching {
namespace {

using testing::BoxSceneSurface;

IcpOptions Options() {
  IcpOptions options;
  options.max_correspondence_distance_m = 1.0;
  options.final_correspondence_distance_m = 0.2;
  options.cauchy_scale_m = 0.05;
  options.convergence_translation_m = 1e-5;
  options.convergence_rotation_rad = 1e-6;
  return options;
}

const Pose3 kTruth(Eigen::Matrix3d(ExpSO3({0.02, -0.01, 0.3})), Eigen::Vector3d(0.8, -0.4, 0.1));

// The target's own points seen from a scan frame: source = truth^-1 * target.
std::vector<Eigen::Vector3f> SourceFrom(const SurfaceCloud& target) {
  std::vector<Eigen::Vector3f> source;
  const Pose3 inverse = kTruth.Inverse();
  for (std::size_t i = 0; i < target.size(); i += 3) {
    source.push_back((inverse * target.points[i].cast<double>()).cast<float>());
  }
  return source;
}

TEST(PointToPlaneIcp, ConvergesToTheKnownTransform) {
  const SurfaceCloud surface = BoxSceneSurface();
  const IcpTarget target(surface);
  const Pose3 start =
      kTruth * ExpSE3((Vector6d() << 0.15, -0.1, 0.05, 0.01, 0.02, -0.05).finished());
  const IcpResult result = AlignPointToPlane(SourceFrom(surface), target, start, Options());
  ASSERT_EQ(result.termination, IcpTermination::kConverged)
      << IcpTerminationName(result.termination);
  EXPECT_LT(TranslationDistance(result.T_target_source, kTruth), 1e-3);
  EXPECT_LT(RotationAngle(result.T_target_source, kTruth), 1e-4);
  EXPECT_LT(result.fitness_rmse_m, 1e-3);
  EXPECT_GT(result.overlap, 0.99);
  EXPECT_EQ(result.num_inliers, result.num_source_points);
}

TEST(PointToPlaneIcp, HessianIsSymmetricPositiveDefiniteForABoxScene) {
  const SurfaceCloud surface = BoxSceneSurface();
  const IcpResult result =
      AlignPointToPlane(SourceFrom(surface), IcpTarget(surface), kTruth, Options());
  ASSERT_EQ(result.termination, IcpTermination::kConverged);
  EXPECT_TRUE(result.hessian.isApprox(result.hessian.transpose()));
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(result.hessian);
  EXPECT_GT(eig.eigenvalues()(0), 1e-3 * eig.eigenvalues()(5));
}

TEST(PointToPlaneIcp, APlaneLeavesThreeDirectionsUnconstrained) {
  PointCloud floor;
  testing::AddGridPatch({-5, -5, 0}, {10, 0, 0}, {0, 10, 0}, 0.1f, &floor);
  floor.sensor_origin = {0, 0, 2};
  PreprocessOptions options;
  options.voxel_size_m = 0.1;
  options.normal_radius_m = 0.3;
  const StatusOr<SurfaceCloud> surface = EstimateNormals(floor, options);
  ASSERT_TRUE(surface.ok());
  const IcpResult result =
      AlignPointToPlane(surface->points, IcpTarget(*surface), Pose3::Identity(), Options());
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(result.hessian);
  EXPECT_LT(eig.eigenvalues()(2), 1e-6 * eig.eigenvalues()(5));  // x, y, yaw are free
}

TEST(PointToPlaneIcp, DegenerateInputsFailAsValues) {
  const SurfaceCloud surface = BoxSceneSurface();
  const IcpTarget target(surface);
  EXPECT_EQ(AlignPointToPlane({}, target, Pose3::Identity(), Options()).termination,
            IcpTermination::kInvalidInput);
  EXPECT_EQ(AlignPointToPlane(SourceFrom(surface), IcpTarget(SurfaceCloud{}), Pose3::Identity(),
                              Options())
                .termination,
            IcpTermination::kInvalidInput);
  // Far from the target: no pair within the correspondence distance.
  const Pose3 far(Eigen::Quaterniond::Identity(), Eigen::Vector3d(500, 0, 0));
  const IcpResult lost = AlignPointToPlane(SourceFrom(surface), target, far, Options());
  EXPECT_EQ(lost.termination, IcpTermination::kTooFewCorrespondences);
}

TEST(ThinToVoxels, KeepsOnePointPerVoxel) {
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 100; ++i) points.push_back({0.01f * i, 0, 0});  // 0 .. 0.99 m
  const std::vector<Eigen::Vector3f> thinned = ThinToVoxels(points, 0.25);
  ASSERT_EQ(thinned.size(), 4u);
  EXPECT_EQ(thinned[0], points[0]);
}

}  // namespace
}  // namespace cmap::matching

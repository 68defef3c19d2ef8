#include "graph/pose_graph.h"

#include <gtest/gtest.h>

#include <cmath>

namespace cmap {
namespace {

PoseConstraint Between(Key a, Key b) {
  PoseConstraint c;
  c.from = a;
  c.to = b;
  c.T_from_to.translation = {1, 0, 0};
  c.kind = ClassifyConstraint(a, b);
  return c;
}

TEST(PoseGraph, ClassifiesConstraintKindsFromKeys) {
  EXPECT_EQ(ClassifyConstraint(MakeKey(0, 3), MakeKey(0, 4)), ConstraintKind::kOdometry);
  EXPECT_EQ(ClassifyConstraint(MakeKey(0, 3), MakeKey(0, 9)), ConstraintKind::kLoopClosure);
  EXPECT_EQ(ClassifyConstraint(MakeKey(0, 3), MakeKey(1, 4)), ConstraintKind::kSeparator);
  EXPECT_EQ(ClassifyConstraint(kEnuBaseKey, MakeKey(1, 4)), ConstraintKind::kAbsolute);
  EXPECT_EQ(ClassifyConstraint(5, 6), ConstraintKind::kOdometry);
}

TEST(PoseGraph, RejectsBadInputAndStaysUnchanged) {
  PoseGraph g;
  ASSERT_TRUE(g.AddPose(0, Pose3()).ok());
  ASSERT_TRUE(g.AddPose(1, Pose3()).ok());
  EXPECT_FALSE(g.AddPose(1, Pose3()).ok());  // duplicate
  Pose3 nan_pose;
  nan_pose.translation.x() = std::nan("");
  EXPECT_FALSE(g.AddPose(2, nan_pose).ok());
  EXPECT_FALSE(g.AddPose(kEnuBaseKey, Pose3()).ok());

  PoseConstraint bad_info = Between(0, 1);
  bad_info.information(3, 3) = -1.0;
  const Status s = g.AddConstraint(bad_info);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("0->1"), std::string::npos) << s.message();
  EXPECT_EQ(g.AddConstraint(Between(0, 7)).code(), StatusCode::kNotFound);
  EXPECT_FALSE(g.AddConstraint(Between(1, 1)).ok());
  EXPECT_EQ(g.num_poses(), 2);
  EXPECT_EQ(g.num_constraints(), 0);

  EXPECT_TRUE(g.AddConstraint(Between(0, 1)).ok());
  EXPECT_TRUE(g.AddConstraint(Between(kEnuBaseKey, 1)).ok());
  EXPECT_TRUE(g.HasAbsoluteConstraints());
  EXPECT_EQ(g.num_constraints(), 2);
}

TEST(PoseGraph, LandmarksAndFixedVertices) {
  PoseGraph g;
  ASSERT_TRUE(g.AddPose(0, Pose3()).ok());
  ASSERT_TRUE(g.AddLandmark(100, {1, 2, 3}).ok());
  EXPECT_FALSE(g.AddLandmark(0, {1, 2, 3}).ok());
  LandmarkConstraint lc{0, 100, {1, 2, 3}, Eigen::Matrix3d::Identity()};
  EXPECT_TRUE(g.AddLandmarkConstraint(lc).ok());
  lc.information = -Eigen::Matrix3d::Identity();
  EXPECT_FALSE(g.AddLandmarkConstraint(lc).ok());
  EXPECT_TRUE(g.SetFixed(0).ok());
  EXPECT_TRUE(g.IsFixed(0));
  EXPECT_FALSE(g.SetFixed(9).ok());
}

}  // namespace
}  // namespace cmap

namespace cmap {
namespace {

TEST(PoseGraph, AttitudePriorsAreValidatedAndKeptOncePerPose) {
  PoseGraph graph;
  ASSERT_TRUE(graph.AddPose(MakeKey(0, 1), Pose3()).ok());
  EXPECT_FALSE(graph.AddAttitudePrior({MakeKey(0, 2), Eigen::Vector3d::UnitZ(), 1.0}).ok()) << "unknown pose";
  EXPECT_FALSE(graph.AddAttitudePrior({MakeKey(0, 1), Eigen::Vector3d(0, 0, 2), 1.0}).ok()) << "not unit";
  EXPECT_FALSE(graph.AddAttitudePrior({MakeKey(0, 1), Eigen::Vector3d(0, NAN, 1), 1.0}).ok());
  EXPECT_FALSE(graph.AddAttitudePrior({MakeKey(0, 1), Eigen::Vector3d::UnitZ(), 0.0}).ok());
  EXPECT_FALSE(graph.AddAttitudePrior({MakeKey(0, 1), Eigen::Vector3d::UnitZ(), INFINITY}).ok());
  EXPECT_TRUE(graph.attitude_priors().empty()) << "a refused prior leaves the graph unchanged";
  EXPECT_TRUE(graph.AddAttitudePrior({MakeKey(0, 1), Eigen::Vector3d(0, 0, 1.0005), 4.0}).ok());
  EXPECT_FALSE(graph.AddAttitudePrior({MakeKey(0, 1), Eigen::Vector3d::UnitZ(), 1.0}).ok()) << "duplicate";
  ASSERT_EQ(graph.attitude_priors().size(), 1u);
  EXPECT_DOUBLE_EQ(graph.attitude_priors()[0].up_in_pose.norm(), 1.0);
  EXPECT_FALSE(graph.HasAbsoluteConstraints()) << "a tilt prior does not anchor the gauge";
}

}  // namespace
}  // namespace cmap

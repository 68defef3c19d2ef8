#include "graph/se3_cost.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/gradient_checker.h>
#include <ceres/manifold.h>
#include <gtest/gtest.h>

#include <random>

#include "geometry/so3.h"
#include "graph/se3_error.h"

namespace cmap {
namespace {

// The residual the solver used before the analytic Jacobians, differentiated
// by Ceres: the reference the analytic cost must reproduce.
struct AutoDiffRelative {
  Pose3 T_i_j;
  Matrix6d sqrt_information;
  template <typename T>
  bool operator()(const T* t_i, const T* q_i, const T* t_j, const T* q_j, T* residual) const {
    const Eigen::Matrix<T, 6, 1> e =
        G2oSe3Error(t_i, q_i, t_j, q_j, T_i_j.translation, T_i_j.rotation);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residual);
    r = sqrt_information.cast<T>() * e;
    return true;
  }
};

struct Sample {
  Pose3 T_world_i, T_world_j, T_i_j;
  Matrix6d information;
};

Pose3 RandomPose(std::mt19937& rng, double angle) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Vector3d axis(n(rng), n(rng), n(rng));
  return Pose3(Eigen::Matrix3d(ExpSO3(angle * axis.normalized())),
               Eigen::Vector3d(3 * n(rng), 3 * n(rng), 3 * n(rng)));
}

// Random poses and information; `angle` of the measurement error decides the
// sign of q_delta's w (beyond pi the error quaternion has w < 0).
Sample RandomSample(std::mt19937& rng, double error_angle) {
  Sample s;
  s.T_world_i = RandomPose(rng, 2.0);
  s.T_world_j = RandomPose(rng, 2.0);
  s.T_i_j = s.T_world_i.Inverse() * s.T_world_j * RandomPose(rng, error_angle);
  Matrix6d a = Matrix6d::Random();
  s.information = a * a.transpose() + Matrix6d::Identity();
  return s;
}

std::vector<const ceres::Manifold*> PoseManifolds(const ceres::Manifold* q, int poses) {
  std::vector<const ceres::Manifold*> m;
  for (int i = 0; i < poses; ++i) m.insert(m.end(), {nullptr, q});
  return m;
}

class Se3CostTest : public ::testing::TestWithParam<double> {};

TEST_P(Se3CostTest, RelativeJacobiansPassGradientChecker) {
  std::mt19937 rng(11);
  ceres::EigenQuaternionManifold quaternion;
  const auto manifolds = PoseManifolds(&quaternion, 2);
  for (int k = 0; k < 20; ++k) {
    Sample s = RandomSample(rng, GetParam());
    RelativePoseCost cost(s.T_i_j, s.information);
    const double* p[4] = {s.T_world_i.translation.data(), s.T_world_i.rotation.coeffs().data(),
                          s.T_world_j.translation.data(), s.T_world_j.rotation.coeffs().data()};
    ceres::GradientChecker checker(&cost, &manifolds, ceres::NumericDiffOptions());
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(p, 1e-7, &results)) << results.error_log;
  }
}

TEST_P(Se3CostTest, AbsoluteJacobiansPassGradientChecker) {
  std::mt19937 rng(12);
  ceres::EigenQuaternionManifold quaternion;
  const auto manifolds = PoseManifolds(&quaternion, 1);
  for (int k = 0; k < 20; ++k) {
    Sample s = RandomSample(rng, GetParam());
    AbsolutePoseCost cost(s.T_world_i * s.T_i_j, s.information);  // T_world_j with an error
    const double* p[2] = {s.T_world_j.translation.data(), s.T_world_j.rotation.coeffs().data()};
    ceres::GradientChecker checker(&cost, &manifolds, ceres::NumericDiffOptions());
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(p, 1e-7, &results)) << results.error_log;
  }
}

// Same residual and the same derivative along the manifold as autodiff, so
// the solver takes the steps it took before, up to rounding.
TEST_P(Se3CostTest, MatchesAutoDiffOnTheManifold) {
  std::mt19937 rng(13);
  ceres::EigenQuaternionManifold quaternion;
  for (int k = 0; k < 20; ++k) {
    Sample s = RandomSample(rng, GetParam());
    RelativePoseCost analytic(s.T_i_j, s.information);
    ceres::AutoDiffCostFunction<AutoDiffRelative, 6, 3, 4, 3, 4> autodiff(
        new AutoDiffRelative{s.T_i_j, s.information.llt().matrixU()});
    const double* p[4] = {s.T_world_i.translation.data(), s.T_world_i.rotation.coeffs().data(),
                          s.T_world_j.translation.data(), s.T_world_j.rotation.coeffs().data()};
    Vector6d r_a, r_d;
    Eigen::Matrix<double, 6, 3, Eigen::RowMajor> ta[2], td[2];
    Eigen::Matrix<double, 6, 4, Eigen::RowMajor> qa[2], qd[2];
    double* ja[4] = {ta[0].data(), qa[0].data(), ta[1].data(), qa[1].data()};
    double* jd[4] = {td[0].data(), qd[0].data(), td[1].data(), qd[1].data()};
    ASSERT_TRUE(analytic.Evaluate(p, r_a.data(), ja));
    ASSERT_TRUE(autodiff.Evaluate(p, r_d.data(), jd));
    const double scale = 1.0 + r_d.norm();
    EXPECT_LT((r_a - r_d).norm(), 1e-12 * scale) << r_a.transpose() << "\n" << r_d.transpose();
    for (int b = 0; b < 2; ++b) {
      EXPECT_LT((ta[b] - td[b]).norm(), 1e-11 * (1.0 + td[b].norm())) << ta[b] << "\n\n" << td[b];
      Eigen::Matrix<double, 4, 3, Eigen::RowMajor> plus;
      quaternion.PlusJacobian(p[2 * b + 1], plus.data());
      const Eigen::Matrix<double, 6, 3> la = qa[b] * plus, ld = qd[b] * plus;
      EXPECT_LT((la - ld).norm(), 1e-11 * (1.0 + ld.norm())) << la << "\n\n" << ld;
    }
  }
}

TEST(Se3Cost, ResidualOnlyEvaluationMatches) {
  std::mt19937 rng(14);
  Sample s = RandomSample(rng, 0.3);
  RelativePoseCost cost(s.T_i_j, s.information);
  const double* p[4] = {s.T_world_i.translation.data(), s.T_world_i.rotation.coeffs().data(),
                        s.T_world_j.translation.data(), s.T_world_j.rotation.coeffs().data()};
  Vector6d with_jacobians, without;
  Eigen::Matrix<double, 6, 4, Eigen::RowMajor> jq;
  double* only_q_j[4] = {nullptr, nullptr, nullptr, jq.data()};
  ASSERT_TRUE(cost.Evaluate(p, with_jacobians.data(), only_q_j));
  ASSERT_TRUE(cost.Evaluate(p, without.data(), nullptr));
  EXPECT_EQ(with_jacobians, without);
}

std::string ErrorAngleName(const ::testing::TestParamInfo<double>& info) {
  static const char* const kNames[] = {"Small", "Large", "BeyondPi"};
  return kNames[info.index];
}

// Small errors (w > 0, the usual case) and errors beyond pi (w < 0, where g2o
// flips the quaternion's sign).
INSTANTIATE_TEST_SUITE_P(ErrorAngles, Se3CostTest, ::testing::Values(0.05, 1.0, 3.5),
                         ErrorAngleName);

}  // namespace
}  // namespace cmap

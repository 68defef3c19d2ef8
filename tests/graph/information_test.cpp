#include "graph/information.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

namespace cmap {
namespace {

TEST(Information, AcceptsIdentityAndRejectsDefects) {
  EXPECT_TRUE(CheckInformation(Matrix6d::Identity()).ok());
  Matrix6d nan = Matrix6d::Identity();
  nan(2, 2) = std::nan("");
  EXPECT_NE(CheckInformation(nan).message().find("non-finite"), std::string::npos);
  Matrix6d asym = Matrix6d::Identity();
  asym(0, 1) = 0.5;
  EXPECT_NE(CheckInformation(asym).message().find("symmetric"), std::string::npos);
  Matrix6d zero = Matrix6d::Identity();
  zero(5, 5) = 0.0;
  EXPECT_NE(CheckInformation(zero).message().find("positive definite"), std::string::npos);
}

// Cubicle's third edge: z coupled with roll and pitch far beyond the diagonal.
Matrix6d CubicleLikeIndefinite() {
  Matrix6d m = Matrix6d::Identity() * 10.0;
  m(2, 3) = m(3, 2) = 84022.0;
  m(2, 4) = m(4, 2) = 132748.0;
  return m;
}

TEST(Information, RejectsCubicleLikeCoupling) {
  const Status s = CheckInformation(CubicleLikeIndefinite());
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("smallest eigenvalue -"), std::string::npos) << s.message();
}

TEST(Information, RepairKeepsDiagonalBlocksAndIsPositiveDefinite) {
  Matrix6d m = CubicleLikeIndefinite();
  m(0, 1) = m(1, 0) = 2.0;  // inside the translation block: kept
  const Matrix6d repaired = RepairInformation(m);
  EXPECT_TRUE(CheckInformation(repaired).ok());
  EXPECT_DOUBLE_EQ(repaired(0, 1), 2.0);
  EXPECT_DOUBLE_EQ(repaired(2, 3), 0.0);
  EXPECT_NEAR(repaired(2, 2), 10.0, 1e-9);
}

TEST(Information, RepairClampsNegativeEigenvaluesInsideABlock) {
  Matrix6d m = Matrix6d::Identity();
  m.block<3, 3>(3, 3) << 1, 2, 0, 2, 1, 0, 0, 0, 1;  // eigenvalues 3, 1, -1
  const Matrix6d repaired = RepairInformation(m);
  Eigen::SelfAdjointEigenSolver<Matrix6d> eig(repaired);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  EXPECT_NEAR(eig.eigenvalues().maxCoeff(), 3.0, 1e-9);
}

TEST(Information, UpperTriangleRoundTrips) {
  Matrix6d m;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) m(i, j) = 1.0 + i + j;
  EXPECT_EQ(FromUpperTriangle(UpperTriangle(m)), m);
  EXPECT_DOUBLE_EQ(UpperTriangle(m)(6), m(1, 1));  // g2o row-major order
}

}  // namespace
}  // namespace cmap

// SO(3) on Eigen: exponential and logarithm maps, hat operator, projection of
// an arbitrary 3x3 matrix to the nearest rotation, chordal distance.
//
// Rotation vectors are in radians (axis * angle). All functions are pure and
// thread-safe. Inputs are assumed finite; callers validate data first.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cmap {

// The skew-symmetric matrix [v]x such that [v]x * w == v.cross(w).
Eigen::Matrix3d Hat(const Eigen::Vector3d& v);

// exp([omega]x), exact (Rodrigues) with a Taylor expansion near zero.
Eigen::Matrix3d ExpSO3(const Eigen::Vector3d& omega);

// The rotation vector of R with angle in [0, pi]. R must be a rotation matrix
// up to rounding; near pi the axis is recovered from the symmetric part.
Eigen::Vector3d LogSO3(const Eigen::Matrix3d& R);

// The rotation matrix closest to M in Frobenius norm (SVD, determinant forced
// to +1). Used after the chordal relaxation, whose solution is not orthogonal.
Eigen::Matrix3d ProjectToSO3(const Eigen::Matrix3d& M);

// ||R1 - R2||_F, the distance the chordal relaxation minimises.
double ChordalDistance(const Eigen::Matrix3d& R1, const Eigen::Matrix3d& R2);

// Unit quaternion with w >= 0 (the hemisphere g2o uses for its error vector).
Eigen::Quaterniond CanonicalQuaternion(const Eigen::Quaterniond& q);

}  // namespace cmap

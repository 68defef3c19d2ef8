// Scan odometry: the motion between two consecutive vertices measured by
// registering the newer vertex's scan to the older one's (point-to-plane ICP
// from the wheel-odometry increment), and fused with the wheel increment.
//
// Why: wheel odometry on regolith drifts by a scale error (slip) and a heading
// bias that hold for the whole drive, so its errors are correlated over the
// tens of metres between encounters, which one independent noise per edge
// cannot describe. A registration of overlapping scans does not share that
// bias: its error is local and independent from one pair to the next. Where
// the terrain leaves a direction unobserved (flat ground: along-track and
// yaw), the registration's Hessian says so and the wheel increment fills it.
//
// Fusion (two Gaussian measurements of one relative pose, right perturbation
// as pose3.h): with delta = LogSE3(z_wheel^-1 * z_scan),
//   information = I_wheel + I_scan,
//   z = z_wheel * ExpSE3(information^-1 * I_scan * delta),
// one Gauss-Newton step of the product, exact to first order in delta (a
// few centimetres and milliradians between consecutive vertices).
//
// Pure functions of their inputs; thread-safe. A scan that cannot be
// registered is a value (accepted == false, with the reason), never an abort.
#pragma once

#include <string>

#include "geometry/pose3.h"
#include "matching/icp.h"
#include "matching/options.h"
#include "matching/types.h"

namespace cmap::mapping {

struct ScanOdometryOptions {
  bool enabled = false;
  // The target: the scans of this much driving before the new one, merged
  // (0: the previous vertex's scan alone).
  double map_length_m = 3.0;
  // information = J^T J / sigma^2 * information_scale. Neighbouring
  // residuals of one surface are not independent (the same rock, the same
  // stretch of ground), so the raw point-to-plane Hessian overstates the
  // registration's certainty by about the points per correlated patch. 0.1
  // left the fused increments of simulated lunar lidar and stereo scans
  // consistent (mean NEES 3.4 and 5.4 of 6); 0.3 made them overconfident.
  double information_scale = 0.1;
  // Refused when further than this from the wheel increment: over one
  // vertex period wheel odometry is off by centimetres, a wrong registration
  // (a repeated structure, too little overlap) by more.
  double gate_m = 0.3;
  double gate_rad = 0.05;

  bool IsValid(std::string* why) const;
};

// The surface a scan offers for registration: matching's step 1 (filter,
// voxel, normals) on the scan in the body frame. Fails as
// FilterAndDownsample / EstimateNormals do.
StatusOr<matching::SurfaceCloud> ScanSurface(const matching::PointCloud& scan_in_body,
                                             const matching::PreprocessOptions& options);

struct ScanRegistration {
  bool accepted = false;
  std::string message;      // why not, when refused
  Pose3 T_previous_current;  // the registration's estimate
  Matrix6d information = Matrix6d::Zero();  // zero unless accepted
  matching::IcpResult icp;
};

// Registers `current` (its vertex's body frame) to `previous` from
// T_previous_current_wheel. Accepted when ICP converges or spends its
// iteration budget (on flat ground the along-track estimate keeps sliding by
// millimetres as correspondences change; the Hessian says that direction is
// weak and the fusion gives it little weight), passes
// constraint_options' inlier, overlap, fitness and conditioning gates, and
// lands within the gates of `options` around the wheel increment.
ScanRegistration RegisterConsecutive(const matching::IcpTarget& previous,
                                     const matching::SurfaceCloud& current,
                                     const Pose3& T_previous_current_wheel,
                                     const ScanOdometryOptions& options,
                                     const matching::IcpOptions& icp_options,
                                     const matching::ConstraintOptions& constraint_options);

struct FusedIncrement {
  Pose3 T_previous_current;
  Matrix6d information;
};

// The product of the wheel and scan measurements of one increment (see the
// file comment). Both informations must be symmetric positive semi-definite
// and their sum positive definite.
FusedIncrement FuseIncrements(const Pose3& z_wheel, const Matrix6d& information_wheel,
                              const Pose3& z_scan, const Matrix6d& information_scan);

}  // namespace cmap::mapping

#include "mapping/scan_odometry.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>

#include "matching/constraint.h"
#include "matching/preprocess.h"

namespace cmap::mapping {

bool ScanOdometryOptions::IsValid(std::string* why) const {
  auto fail = [&](const char* field) {
    if (why) *why = fmt::format("front_end.scan_odometry.{} must be positive", field);
    return false;
  };
  if (!(map_length_m >= 0)) {
    if (why) *why = "front_end.scan_odometry.map_length_m must be >= 0";
    return false;
  }
  if (!(information_scale > 0)) return fail("information_scale");
  if (!(gate_m > 0)) return fail("gate_m");
  if (!(gate_rad > 0)) return fail("gate_rad");
  return true;
}

StatusOr<matching::SurfaceCloud> ScanSurface(const matching::PointCloud& scan_in_body,
                                             const matching::PreprocessOptions& options) {
  auto filtered = matching::FilterAndDownsample(scan_in_body, options);
  if (!filtered.ok()) return filtered.status();
  return matching::EstimateNormals(*filtered, options);
}

ScanRegistration RegisterConsecutive(const matching::IcpTarget& previous,
                                     const matching::SurfaceCloud& current,
                                     const Pose3& T_previous_current_wheel,
                                     const ScanOdometryOptions& options,
                                     const matching::IcpOptions& icp_options,
                                     const matching::ConstraintOptions& constraint_options) {
  ScanRegistration r;
  r.icp = matching::AlignPointToPlane(matching::ThinToVoxels(current.points, icp_options.source_voxel_size_m),
                                      previous, T_previous_current_wheel, icp_options);
  r.T_previous_current = r.icp.T_target_source;
  if (r.icp.termination != matching::IcpTermination::kConverged && r.icp.termination != matching::IcpTermination::kMaxIterations) {
    r.message = fmt::format("ICP: {}", matching::IcpTerminationName(r.icp.termination));
    return r;
  }
  const matching::MatchTermination gates = matching::ApplyGates(
      matching::Refinement::kIcpPointToPlane, r.icp.num_inliers, r.icp.overlap, r.icp.fitness_rmse_m,
      r.icp.hessian, constraint_options, &r.message);
  if (gates != matching::MatchTermination::kAccepted) return r;
  const double moved_m = TranslationDistance(r.T_previous_current, T_previous_current_wheel);
  const double turned_rad = RotationAngle(r.T_previous_current, T_previous_current_wheel);
  if (moved_m > options.gate_m || turned_rad > options.gate_rad) {
    r.message = fmt::format("{:.3f} m / {:.4f} rad from the wheel increment (gates {} m / {} rad)", moved_m,
                            turned_rad, options.gate_m, options.gate_rad);
    return r;
  }
  matching::ConstraintOptions scaled = constraint_options;
  scaled.information_scale = options.information_scale;
  r.information = matching::InformationFromHessian(r.icp.hessian, r.icp.fitness_rmse_m, scaled);
  r.accepted = true;
  return r;
}

FusedIncrement FuseIncrements(const Pose3& z_wheel, const Matrix6d& information_wheel,
                              const Pose3& z_scan, const Matrix6d& information_scan) {
  FusedIncrement f;
  f.information = information_wheel + information_scan;
  f.information = 0.5 * (f.information + f.information.transpose()).eval();
  const Vector6d delta = LogSE3(z_wheel.Inverse() * z_scan);
  const Vector6d step = f.information.ldlt().solve(information_scan * delta);
  f.T_previous_current = z_wheel * ExpSE3(step);
  return f;
}

}  // namespace cmap::mapping

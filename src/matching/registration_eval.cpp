#include "matching/registration_eval.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "geometry/so3.h"

namespace cmap::matching {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

Eigen::Vector3d RandomUnitVector(std::mt19937_64& rng) {
  std::normal_distribution<double> normal;
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
  } while (v.norm() < 1e-9);
  return v.normalized();
}

PointCloud Moved(const PointCloud& cloud, const Pose3& T) {
  PointCloud moved = cloud;
  for (Eigen::Vector3f& p : moved.points) p = (T * p.cast<double>()).cast<float>();
  moved.sensor_origin = (T * cloud.sensor_origin.cast<double>()).cast<float>();
  return moved;
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

ReposeTrial RunTrial(SubmapMatcher& matcher, const PointCloud& source, const Pose3& reference,
                     const ReposeOptions& options, int index) {
  ReposeTrial trial;
  trial.perturbation = ReposePerturbation(options, index);
  StatusOr<ScanFeatures> features =
      matcher.ExtractFeatures(Moved(source, trial.perturbation), &trial.timings);
  if (!features.ok()) {
    trial.feature_error = features.status().ToString();
    trial.constraint.message = trial.feature_error;
    return trial;
  }
  trial.constraint = matcher.Match(*features, Pose3::Identity(), &trial.timings);
  const Pose3 truth = reference * trial.perturbation.Inverse();
  trial.rotation_error_deg = RotationAngle(trial.constraint.T_keyframe_scan, truth) * kDegPerRad;
  trial.translation_error_m = TranslationDistance(trial.constraint.T_keyframe_scan, truth);
  trial.success = trial.constraint.accepted() &&
                  trial.rotation_error_deg <= options.max_rotation_error_deg &&
                  trial.translation_error_m <= options.max_translation_error_m;
  return trial;
}

}  // namespace

Pose3 ReposePerturbation(const ReposeOptions& options, int index) {
  std::mt19937_64 rng(options.seed * 1000003u + static_cast<std::uint64_t>(index));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double angle_rad = (options.min_rotation_deg +
                            (options.max_rotation_deg - options.min_rotation_deg) * unit(rng)) /
                           kDegPerRad;
  const Eigen::Vector3d axis = RandomUnitVector(rng);
  const double distance_m = options.min_translation_m +
                            (options.max_translation_m - options.min_translation_m) * unit(rng);
  const Eigen::Vector3d direction = RandomUnitVector(rng);
  return Pose3(Eigen::Matrix3d(ExpSO3(angle_rad * axis)), Eigen::Vector3d(distance_m * direction));
}

StatusOr<ReposeSummary> RunReposeTrials(const PointCloud& source, const PointCloud& target,
                                        const Pose3& reference_T_target_source,
                                        const MatchingOptions& matching,
                                        const ReposeOptions& options) {
  StatusOr<std::unique_ptr<SubmapMatcher>> matcher = SubmapMatcher::Create(matching, 0);
  if (!matcher.ok()) return matcher.status();
  ReposeSummary summary;
  const StatusOr<ScanFeatures> target_features =
      (*matcher)->ExtractFeatures(target, &summary.target_timings);
  if (!target_features.ok()) return target_features.status();
  const StatusOr<LandmarkSummary> added =
      (*matcher)->AddKeyframe(0, 0.0, Pose3::Identity(), *target_features);
  if (!added.ok()) return added.status();

  std::vector<double> rotation_errors, translation_errors;
  for (int i = 0; i < options.trials; ++i) {
    summary.trials.push_back(RunTrial(**matcher, source, reference_T_target_source, options, i));
    const ReposeTrial& trial = summary.trials.back();
    summary.successes += trial.success ? 1 : 0;
    rotation_errors.push_back(trial.rotation_error_deg);
    translation_errors.push_back(trial.translation_error_m);
  }
  summary.median_rotation_error_deg = Median(rotation_errors);
  summary.median_translation_error_m = Median(translation_errors);
  return summary;
}

}  // namespace cmap::matching

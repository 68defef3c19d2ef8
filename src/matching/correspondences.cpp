#include "matching/correspondences.h"

#include <Eigen/Core>
#include <cassert>
#include <cmath>
#include <limits>

namespace cmap::matching {
namespace {

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstRows = Eigen::Map<const RowMajor>;

ConstRows View(const DescriptorRows& rows) { return ConstRows(rows.data, rows.rows, rows.dim); }

float ClampedDistance(float squared) { return std::sqrt(std::max(squared, 0.0f)); }

// ||x - y||^2 = ||x||^2 + ||y||^2 - 2 x.y, all pairs in one product.
Eigen::MatrixXf SquaredDistances(const DescriptorRows& a, const DescriptorRows& b) {
  const ConstRows A = View(a);
  const ConstRows B = View(b);
  return ((-2.0f * (A * B.transpose())).colwise() + A.rowwise().squaredNorm()).rowwise() +
         B.rowwise().squaredNorm().transpose();
}

// Row and column minima of `distances2`; +inf entries are no candidates.
void Nearest(const Eigen::MatrixXf& distances2, std::vector<NearestRow>* a_to_b,
             std::vector<NearestRow>* b_to_a) {
  a_to_b->assign(static_cast<std::size_t>(distances2.rows()), NearestRow{});
  b_to_a->assign(static_cast<std::size_t>(distances2.cols()), NearestRow{});
  if (distances2.size() == 0) return;
  for (Eigen::Index i = 0; i < distances2.rows(); ++i) {
    Eigen::Index j = 0;
    const float d2 = distances2.row(i).minCoeff(&j);
    if (std::isfinite(d2)) (*a_to_b)[static_cast<std::size_t>(i)] = {static_cast<int>(j), ClampedDistance(d2)};
  }
  for (Eigen::Index j = 0; j < distances2.cols(); ++j) {
    Eigen::Index i = 0;
    const float d2 = distances2.col(j).minCoeff(&i);
    if (std::isfinite(d2)) (*b_to_a)[static_cast<std::size_t>(j)] = {static_cast<int>(i), ClampedDistance(d2)};
  }
}

}  // namespace

void NearestRowsBothWays(const DescriptorRows& a, const DescriptorRows& b,
                         std::vector<NearestRow>* a_to_b, std::vector<NearestRow>* b_to_a) {
  assert(a.dim == b.dim || a.rows == 0 || b.rows == 0);
  if (a.rows == 0 || b.rows == 0) {
    Nearest(Eigen::MatrixXf(a.rows, b.rows), a_to_b, b_to_a);
    return;
  }
  Nearest(SquaredDistances(a, b), a_to_b, b_to_a);
}

std::vector<Correspondence> MatchDescriptorsNearPrior(const DescriptorRows& source,
                                                      const std::vector<Eigen::Vector3d>& source_in_frame,
                                                      const DescriptorRows& target,
                                                      const std::vector<Eigen::Vector3d>& target_in_frame,
                                                      double radius_m, const CorrespondenceOptions& options) {
  assert(source_in_frame.size() == static_cast<std::size_t>(source.rows));
  assert(target_in_frame.size() == static_cast<std::size_t>(target.rows));
  if (source.rows == 0 || target.rows == 0) return {};
  Eigen::MatrixXf distances2 = SquaredDistances(source, target);
  const double r2 = radius_m * radius_m;
  for (int i = 0; i < source.rows; ++i) {
    for (int j = 0; j < target.rows; ++j) {
      if ((source_in_frame[static_cast<std::size_t>(i)] - target_in_frame[static_cast<std::size_t>(j)])
              .squaredNorm() > r2) {
        distances2(i, j) = std::numeric_limits<float>::infinity();
      }
    }
  }
  std::vector<NearestRow> source_to_target, target_to_source;
  Nearest(distances2, &source_to_target, &target_to_source);
  return SelectCorrespondences(source_to_target, target_to_source, options);
}

std::vector<Correspondence> SelectCorrespondences(const std::vector<NearestRow>& a_to_b,
                                                  const std::vector<NearestRow>& b_to_a,
                                                  const CorrespondenceOptions& options) {
  std::vector<Correspondence> pairs;
  for (std::size_t i = 0; i < a_to_b.size(); ++i) {
    const NearestRow& best = a_to_b[i];
    if (best.index < 0 || static_cast<std::size_t>(best.index) >= b_to_a.size()) continue;
    if (best.distance > options.max_descriptor_distance) continue;
    if (options.mutual_check &&
        b_to_a[static_cast<std::size_t>(best.index)].index != static_cast<int>(i)) {
      continue;
    }
    pairs.push_back({static_cast<int>(i), best.index, best.distance});
  }
  return pairs;
}

std::vector<Correspondence> MatchDescriptors(const DescriptorRows& source,
                                             const DescriptorRows& target,
                                             const CorrespondenceOptions& options) {
  std::vector<NearestRow> source_to_target;
  std::vector<NearestRow> target_to_source;
  NearestRowsBothWays(source, target, &source_to_target, &target_to_source);
  return SelectCorrespondences(source_to_target, target_to_source, options);
}

}  // namespace cmap::matching

#include "matching/correspondences.h"

#include <Eigen/Core>
#include <cassert>
#include <cmath>

namespace cmap::matching {
namespace {

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstRows = Eigen::Map<const RowMajor>;

ConstRows View(const DescriptorRows& rows) { return ConstRows(rows.data, rows.rows, rows.dim); }

float ClampedDistance(float squared) { return std::sqrt(std::max(squared, 0.0f)); }

}  // namespace

void NearestRowsBothWays(const DescriptorRows& a, const DescriptorRows& b,
                         std::vector<NearestRow>* a_to_b, std::vector<NearestRow>* b_to_a) {
  assert(a.dim == b.dim || a.rows == 0 || b.rows == 0);
  a_to_b->assign(static_cast<std::size_t>(a.rows), NearestRow{});
  b_to_a->assign(static_cast<std::size_t>(b.rows), NearestRow{});
  if (a.rows == 0 || b.rows == 0) return;
  const ConstRows A = View(a);
  const ConstRows B = View(b);
  // ||x - y||^2 = ||x||^2 + ||y||^2 - 2 x.y, all pairs in one product.
  const Eigen::MatrixXf distances2 =
      ((-2.0f * (A * B.transpose())).colwise() + A.rowwise().squaredNorm()).rowwise() +
      B.rowwise().squaredNorm().transpose();
  for (int i = 0; i < a.rows; ++i) {
    Eigen::Index j = 0;
    const float d2 = distances2.row(i).minCoeff(&j);
    (*a_to_b)[static_cast<std::size_t>(i)] = {static_cast<int>(j), ClampedDistance(d2)};
  }
  for (int j = 0; j < b.rows; ++j) {
    Eigen::Index i = 0;
    const float d2 = distances2.col(j).minCoeff(&i);
    (*b_to_a)[static_cast<std::size_t>(j)] = {static_cast<int>(i), ClampedDistance(d2)};
  }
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

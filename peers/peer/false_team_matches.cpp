#include "peers/peer/false_team_matches.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <utility>

namespace cmap::peers {

Matrix6d TypicalMatchInformation() {
  const double sigma_m = 0.05, sigma_rad = 0.5 * M_PI / 180.0;
  Vector6d diagonal;
  diagonal << Eigen::Vector3d::Constant(1.0 / (sigma_m * sigma_m)), Eigen::Vector3d::Constant(1.0 / (sigma_rad * sigma_rad));
  return diagonal.asDiagonal();
}

namespace {

// By key: summaries arrive in any order, the draws must not depend on it.
std::vector<KeyframePose> SortedByKey(std::vector<KeyframePose> keyframes) {
  std::sort(keyframes.begin(), keyframes.end(),
            [](const KeyframePose& a, const KeyframePose& b) { return a.key < b.key; });
  return keyframes;
}

}  // namespace

std::vector<PoseConstraint> DrawFalseTeamMatches(int count, std::uint64_t seed, const std::vector<KeyframePose>& own_in,
                                                 const std::vector<KeyframePose>& others_in,
                                                 const Matrix6d& information, double min_apart_m) {
  const std::vector<KeyframePose> own = SortedByKey(own_in), others = SortedByKey(others_in);
  std::vector<PoseConstraint> out;
  if (count <= 0 || own.empty() || others.empty()) return out;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick_own(0, own.size() - 1), pick_other(0, others.size() - 1);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), range(1.0, 8.0), height(-0.3, 0.3);
  std::set<std::pair<Key, Key>> drawn;
  // Far pairs are most pairs on a team's terrain; the bound only ends a hopeless search.
  for (int attempt = 0; attempt < 100 * count && static_cast<int>(out.size()) < count; ++attempt) {
    const KeyframePose& to = own[pick_own(rng)];
    const KeyframePose& from = others[pick_other(rng)];
    const double bearing = angle(rng), r = range(rng), dz = height(rng), yaw = angle(rng);
    if (TranslationDistance(to.T_team_keyframe, from.T_team_keyframe) < min_apart_m) continue;
    if (!drawn.emplace(from.key, to.key).second) continue;
    PoseConstraint c;
    c.from = from.key;
    c.to = to.key;
    c.T_from_to = Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
                        Eigen::Vector3d(r * std::cos(bearing), r * std::sin(bearing), dz));
    c.information = information;
    c.kind = ConstraintKind::kSeparator;
    out.push_back(c);
  }
  return out;
}

}  // namespace cmap::peers

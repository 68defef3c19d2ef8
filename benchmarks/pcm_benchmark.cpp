// PCM on one robot pair (outliers::SeparatorConsistency): how its cost
// grows with the separators per pair (10, 100, 1000), half of them random
// outliers, on two synthetic 2000-pose random walks whose true separators
// join random vertex pairs. Single-threaded; the odometry chains are
// built outside the timed loop, as a peer builds them once per chain.
#include <benchmark/benchmark.h>

#include <random>

#include "geometry/pose3.h"
#include "outliers/pcm.h"

namespace cmap::outliers {
namespace {

constexpr int kPoses = 2000;

Matrix6d Information(double sigma_t, double sigma_r) {
  Vector6d var;
  var << Eigen::Vector3d::Constant(sigma_t * sigma_t), Eigen::Vector3d::Constant(0.25 * sigma_r * sigma_r);
  return var.cwiseInverse().asDiagonal();
}

Vector6d Noise(double sigma_t, double sigma_r, std::mt19937& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vector6d x;
  x << sigma_t * n(rng), sigma_t * n(rng), sigma_t * n(rng), sigma_r * n(rng), sigma_r * n(rng), sigma_r * n(rng);
  return x;
}

// A random walk of 1 m steps with noisy odometry (0.05 m, 0.01 rad per step).
struct Walk {
  std::vector<Pose3> T_world_true;
  PoseGraph graph;
};

Walk MakeWalk(RobotId robot, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Walk w;
  w.T_world_true.push_back(Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(u(rng), u(rng), 0.0)));
  (void)w.graph.AddPose(MakeKey(robot, 0), Pose3());
  for (int k = 1; k < kPoses; ++k) {
    Vector6d step;
    step << 1.0, 0.2 * u(rng), 0.05 * u(rng), 0.02 * u(rng), 0.02 * u(rng), 0.3 * u(rng);
    w.T_world_true.push_back(w.T_world_true.back() * ExpSE3(step));
    PoseConstraint c;
    c.from = MakeKey(robot, k - 1);
    c.to = MakeKey(robot, k);
    c.kind = ConstraintKind::kOdometry;
    c.T_from_to = w.T_world_true[k - 1].Inverse() * w.T_world_true[k] * ExpSE3(Noise(0.05, 0.01, rng));
    c.information = Information(0.05, 0.01);
    (void)w.graph.AddPose(c.to, Pose3());
    (void)w.graph.AddConstraint(c);
  }
  return w;
}

void BM_PairConsistency(benchmark::State& state) {
  const int separators = static_cast<int>(state.range(0));
  std::mt19937 rng(7);
  const Walk a = MakeWalk(0, rng), b = MakeWalk(1, rng);
  const auto chain_a = OdometryChain::Build(a.graph), chain_b = OdometryChain::Build(b.graph);
  std::uniform_int_distribution<int> vertex(0, kPoses - 1);
  std::vector<PoseConstraint> list;
  for (int n = 0; n < separators; ++n) {
    const int i = vertex(rng), k = vertex(rng);
    PoseConstraint c;
    c.from = MakeKey(0, i);
    c.to = MakeKey(1, k);
    c.kind = ConstraintKind::kSeparator;
    const Pose3 truth = a.T_world_true[i].Inverse() * b.T_world_true[k];
    c.T_from_to = n % 2 == 0 ? truth * ExpSE3(Noise(0.1, 0.01, rng))
                             : truth * ExpSE3(Noise(5.0, 1.0, rng));  // an outlier
    c.information = Information(0.1, 0.01);
    list.push_back(c);
  }
  PcmOptions options;
  std::int64_t kept = 0;
  bool exact = true;
  for (auto _ : state) {
    auto result = SeparatorConsistency(0, *chain_a, 1, *chain_b, list, options);
    kept = result->kept;
    exact = result->exact;
    benchmark::DoNotOptimize(kept);
  }
  state.counters["kept"] = static_cast<double>(kept);
  state.counters["exact"] = exact ? 1.0 : 0.0;
}
BENCHMARK(BM_PairConsistency)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cmap::outliers

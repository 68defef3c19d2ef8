// Point-to-plane ICP (matching/icp.h) as loop closure and scan odometry use
// it: one simulated scan against a simulated 10 m submap's surface, from an
// initial guess 0.3 m and 2 degrees off the truth; and the one-off cost of
// the target's nearest-neighbour index.
#include <benchmark/benchmark.h>

#include "lunar_scans.h"
#include "matching/icp.h"

namespace cmap::benchmarks {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

struct IcpCase {
  matching::MatchingOptions options;
  matching::SurfaceCloud target_surface;
  std::vector<Eigen::Vector3f> source;  // thinned, in the source scan's frame
  Pose3 T_target_source;                // truth
  Pose3 T_init;
  std::string error;
};

IcpCase MakeCase() {
  IcpCase c;
  auto surface = Surface(SimulatedSubmap(), c.options.preprocess);
  if (!surface.ok()) {
    c.error = surface.status().message();
    return c;
  }
  c.target_surface = *surface;
  // The source: a scan 1 m on and turned 3 degrees, as between keyframes.
  const Pose3 T_world_source = SensorPose(1.0f, 3 * kDegToRad);
  c.T_target_source = SensorPose(0.0f, 0.0).Inverse() * T_world_source;
  c.source = matching::ThinToVoxels(SimulatedScan(T_world_source, 7).points,
                                    c.options.icp.source_voxel_size_m);
  const Vector6d off = (Vector6d() << 0.2, -0.2, 0.05, 0.0, 0.0, 2 * kDegToRad).finished();
  c.T_init = c.T_target_source * ExpSE3(off);
  return c;
}

const IcpCase& TheCase() {
  static const IcpCase c = MakeCase();
  return c;
}

bool Ready(benchmark::State& state, const IcpCase& c) {
  if (!c.error.empty()) state.SkipWithError(c.error.c_str());
  return c.error.empty();
}

void BM_AlignPointToPlane(benchmark::State& state) {
  const IcpCase& c = TheCase();
  if (!Ready(state, c)) return;
  const matching::IcpTarget target(c.target_surface);
  matching::IcpResult result;
  for (auto _ : state) {
    result = matching::AlignPointToPlane(c.source, target, c.T_init, c.options.icp);
    benchmark::DoNotOptimize(result);
  }
  state.counters["source_points"] = static_cast<double>(c.source.size());
  state.counters["target_points"] = static_cast<double>(c.target_surface.size());
  state.counters["iterations"] = result.iterations;
  // Not a test, but a benchmark of a failing ICP would time the wrong thing.
  state.counters["error_m"] = TranslationDistance(result.T_target_source, c.T_target_source);
  if (result.termination != matching::IcpTermination::kConverged) {
    state.SkipWithError(matching::IcpTerminationName(result.termination));
  }
}

// The target's k-d tree, built once per keyframe.
void BM_BuildIcpTarget(benchmark::State& state) {
  const IcpCase& c = TheCase();
  if (!Ready(state, c)) return;
  for (auto _ : state) {
    matching::IcpTarget target(c.target_surface);
    benchmark::DoNotOptimize(target);
  }
  state.counters["target_points"] = static_cast<double>(c.target_surface.size());
}

BENCHMARK(BM_AlignPointToPlane)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BuildIcpTarget)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cmap::benchmarks

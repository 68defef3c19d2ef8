// The descriptor stage of submap matching (matching/descriptors.h) and the
// two steps before it that every submap pays, preprocessing and keypoints,
// on a simulated 10 m lunar submap with the default MatchingOptions.
#include <benchmark/benchmark.h>

#include "lunar_scans.h"
#include "matching/descriptors.h"
#include "matching/keypoints.h"

namespace cmap::benchmarks {
namespace {

// The submap's surface and keypoints, computed once outside the timing.
struct Submap {
  matching::MatchingOptions options;
  matching::PointCloud cloud;
  matching::SurfaceCloud surface;
  std::vector<int> keypoints;
  std::string error;  // non-empty when a stage failed
};

Submap MakeSubmap() {
  Submap s;
  s.cloud = SimulatedSubmap();
  auto surface = Surface(s.cloud, s.options.preprocess);
  if (!surface.ok()) {
    s.error = surface.status().message();
    return s;
  }
  s.surface = *surface;
  auto keypoints = matching::DetectKeypoints(s.surface, s.options.keypoints);
  if (!keypoints.ok()) {
    s.error = keypoints.status().message();
    return s;
  }
  s.keypoints = *keypoints;
  return s;
}

const Submap& TheSubmap() {
  static const Submap submap = MakeSubmap();
  return submap;
}

// Skips the benchmark when the submap could not be prepared.
bool Ready(benchmark::State& state, const Submap& s) {
  if (!s.error.empty()) state.SkipWithError(s.error.c_str());
  return s.error.empty();
}

// Range filter, voxel grid and PCA normals of the raw merged scans.
void BM_PreprocessSubmap(benchmark::State& state) {
  const Submap& s = TheSubmap();
  if (!Ready(state, s)) return;
  for (auto _ : state) {
    auto surface = Surface(s.cloud, s.options.preprocess);
    benchmark::DoNotOptimize(surface);
  }
  state.counters["raw_points"] = static_cast<double>(s.cloud.size());
  state.counters["surface_points"] = static_cast<double>(s.surface.size());
}

void BM_DetectKeypoints(benchmark::State& state) {
  const Submap& s = TheSubmap();
  if (!Ready(state, s)) return;
  for (auto _ : state) {
    auto keypoints = matching::DetectKeypoints(s.surface, s.options.keypoints);
    benchmark::DoNotOptimize(keypoints);
  }
  state.counters["keypoints"] = static_cast<double>(s.keypoints.size());
}

// FPFH-33 at every keypoint over the whole surface.
void BM_ComputeDescriptors(benchmark::State& state) {
  const Submap& s = TheSubmap();
  if (!Ready(state, s)) return;
  std::size_t described = 0;
  for (auto _ : state) {
    auto features = matching::ComputeDescriptors(s.surface, s.keypoints, s.options.descriptors);
    described = features.ok() ? features->size() : 0;
    benchmark::DoNotOptimize(features);
  }
  state.counters["keypoints"] = static_cast<double>(s.keypoints.size());
  state.counters["described"] = static_cast<double>(described);
}

BENCHMARK(BM_PreprocessSubmap)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectKeypoints)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ComputeDescriptors)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cmap::benchmarks

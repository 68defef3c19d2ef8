// The team map's two hot paths (issue 13's speed targets): placing one
// keyframe chunk into the global cloud and the elevation map, and re-placing
// every chunk after a round moved the poses. Synthetic chunks: a patch of
// rolling ground around each keyframe of a 30 x 30 keyframe lawnmower, one
// point per chunk-voxel column, as map::BuildMapChunk leaves a lidar scan.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "map/elevation_map.h"
#include "map/voxel_map.h"

namespace cmap::map {
namespace {

double Terrain(double x, double y) { return 0.4 * std::sin(x / 5.0) * std::cos(y / 7.0); }

Pose3 KeyframePose(int k) {
  const int row = k / 30, col = k % 30;
  const double x = 2.0 * (row % 2 == 0 ? col : 29 - col), y = 2.0 * row;
  return Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * k, Eigen::Vector3d::UnitZ())),
               Eigen::Vector3d(x, y, Terrain(x, y) + 1.0));
}

// `points` ground points within a square around keyframe k, in its frame.
MapChunk GroundChunk(int k, int points, std::mt19937& rng) {
  const Pose3 T_world_keyframe = KeyframePose(k);
  const Pose3 T_keyframe_world = T_world_keyframe.Inverse();
  const int side = static_cast<int>(std::sqrt(static_cast<double>(points)));
  const double spacing_m = 0.1, half = 0.5 * side * spacing_m;
  std::normal_distribution<double> noise(0.0, 0.01);
  MapChunk chunk;
  chunk.robot = 0;
  chunk.keyframe = MakeKey(0, k);
  chunk.stamp_s = k;
  chunk.voxel_size_m = spacing_m;
  chunk.points_in_keyframe.resize(3, side * side);
  for (int i = 0; i < side; ++i) {
    for (int j = 0; j < side; ++j) {
      const double x = T_world_keyframe.translation.x() - half + i * spacing_m;
      const double y = T_world_keyframe.translation.y() - half + j * spacing_m;
      const Eigen::Vector3d p(x, y, Terrain(x, y) + noise(rng));
      chunk.points_in_keyframe.col(i * side + j) = (T_keyframe_world * p).cast<float>();
    }
  }
  return chunk;
}

std::vector<MapChunk> Chunks(int count, int points) {
  std::mt19937 rng(3);
  std::vector<MapChunk> chunks;
  for (int k = 0; k < count; ++k) chunks.push_back(GroundChunk(k, points, rng));
  return chunks;
}

// One chunk into both maps, with the maps already holding `range(1)` chunks.
void BM_InsertChunk(benchmark::State& state) {
  const int points = static_cast<int>(state.range(0));
  const int held = static_cast<int>(state.range(1));
  const std::vector<MapChunk> chunks = Chunks(held + 64, points);
  VoxelMap voxels = std::move(VoxelMap::Create({})).value();
  ElevationMap elevation = std::move(ElevationMap::Create({})).value();
  for (int k = 0; k < held; ++k) {
    (void)voxels.AddChunk(chunks[k], KeyframePose(k));
  }
  int next = held;
  for (auto _ : state) {
    state.PauseTiming();
    if (next == static_cast<int>(chunks.size())) {
      state.SkipWithError("ran out of chunks");
      break;
    }
    MapChunk chunk = chunks[next];
    const Pose3 T = KeyframePose(next++);
    state.ResumeTiming();
    const PlacedChunk placed{&chunk, T, Eigen::Vector3d::Zero(), {}};
    benchmark::DoNotOptimize(elevation.AddChunk(placed));
    benchmark::DoNotOptimize(voxels.AddChunk(std::move(chunk), T));
  }
}
BENCHMARK(BM_InsertChunk)->Args({5000, 500})->Args({20000, 500})->Iterations(60)
    ->Unit(benchmark::kMillisecond);

// Every chunk of the map moved by a round: `range(2)` = 0 a 3 cm shift (most
// points stay in their voxel), 1 a 0.3 m shift and 1 degree of yaw (most change voxel).
void BM_ReplaceAll(benchmark::State& state) {
  const int count = static_cast<int>(state.range(0));
  const int points = static_cast<int>(state.range(1));
  const bool large = state.range(2) != 0;
  VoxelMap voxels = std::move(VoxelMap::Create({})).value();
  std::vector<MapChunk> chunks = Chunks(count, points);
  for (int k = 0; k < count; ++k) (void)voxels.AddChunk(std::move(chunks[k]), KeyframePose(k));
  std::vector<std::map<Key, Pose3>> sets(2);
  for (int k = 0; k < count; ++k) {
    Pose3 T = KeyframePose(k);
    sets[0][MakeKey(0, k)] = T;
    if (large) {
      T.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.0175, Eigen::Vector3d::UnitZ())) * T.rotation;
      T.translation += Eigen::Vector3d(0.3, -0.2, 0.05);
    } else {
      T.translation += Eigen::Vector3d(0.03, 0.0, 0.01);
    }
    sets[1][MakeKey(0, k)] = T;
  }
  int which = 1;
  for (auto _ : state) {
    benchmark::DoNotOptimize(voxels.UpdatePoses(sets[which]));
    which = 1 - which;
  }
  state.counters["voxels"] = voxels.num_voxels();
  state.counters["points"] = static_cast<double>(voxels.num_points());
}
BENCHMARK(BM_ReplaceAll)->Args({900, 5000, 0})->Args({900, 5000, 1})->Args({900, 20000, 0})
    ->Args({900, 20000, 1})->Iterations(4)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cmap::map

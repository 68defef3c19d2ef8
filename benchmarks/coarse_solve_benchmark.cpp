// The coarse correction (consensus/coarse.h): one agent's share of the
// coarse normal equations, and the solve every agent makes of the team's
// summed shares. Sphere team as in local_solve_benchmark.cpp (argument:
// poses per ring), four robots, the default chunk of 5 poses.
#include <benchmark/benchmark.h>

#include "consensus/coarse.h"
#include "sphere_team.h"

namespace cmap::benchmarks {
namespace {

constexpr int kRobots = 4;
constexpr std::uint64_t kChunkPoses = 5;  // AgentOptions::coarse_chunk_poses

const SphereTeam& Team(int per_ring) { return CachedSphereTeam(per_ring, kRobots); }

// Robot 0 holds the gauge: its first vertex is pinned.
std::set<Key> Fixed(const RobotSubgraph& robot) {
  if (robot.robot != 0) return {};
  return {robot.inner.poses().begin()->first};
}

consensus::CoarseContribution Share(const SphereTeam& team, const RobotSubgraph& robot) {
  return consensus::ComputeCoarseContribution(robot, Fixed(robot), kChunkPoses, SolverOptions{},
                                              robot.inner.poses(), NeighbourPoses(team, robot));
}

// One interior robot's share (its inner constraints between chunks and half
// of each separator).
void BM_ComputeCoarseContribution(benchmark::State& state) {
  const SphereTeam& team = Team(static_cast<int>(state.range(0)));
  const RobotSubgraph& robot = team.robots[1];
  const auto own = robot.inner.poses();
  const auto neighbours = NeighbourPoses(team, robot);
  for (auto _ : state) {
    auto share = consensus::ComputeCoarseContribution(robot, Fixed(robot), kChunkPoses,
                                                      SolverOptions{}, own, neighbours);
    benchmark::DoNotOptimize(share);
  }
  state.counters["poses"] = robot.inner.num_poses();
}

// The sum of every robot's share and its sparse solve.
void BM_SolveCoarse(benchmark::State& state) {
  const SphereTeam& team = Team(static_cast<int>(state.range(0)));
  std::map<RobotId, consensus::CoarseContribution> shares;
  std::set<RobotId> live;
  for (const RobotSubgraph& robot : team.robots) {
    shares[robot.robot] = Share(team, robot);
    live.insert(robot.robot);
  }
  std::size_t variables = 0;
  for (auto _ : state) {
    auto delta = consensus::SolveCoarse(shares, live);
    if (!delta.ok()) {
      state.SkipWithError(delta.status().message().c_str());
      break;
    }
    variables = delta->size();
    benchmark::DoNotOptimize(delta);
  }
  state.counters["team_poses"] = static_cast<double>(team.poses.size());
  state.counters["chunks"] = static_cast<double>(variables);
}

BENCHMARK(BM_ComputeCoarseContribution)->Arg(20)->Arg(50)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SolveCoarse)->Arg(20)->Arg(50)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cmap::benchmarks

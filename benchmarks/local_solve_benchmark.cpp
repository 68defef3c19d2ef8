// The three local solves of one agent (consensus/local_problem.h), each on
// an interior robot of a sphere team: two neighbours, separators at both
// ends. Argument: poses per ring (rings = per ring), so 20 is a 400-pose
// team and 50 the size of sphere2500; four robots.
#include <benchmark/benchmark.h>

#include "consensus/local_problem.h"
#include "sphere_team.h"

namespace cmap::benchmarks {
namespace {

constexpr int kRobots = 4;
constexpr int kRobot = 1;  // interior: neighbours on both sides, not the gauge holder

const SphereTeam& Team(int per_ring) { return CachedSphereTeam(per_ring, kRobots); }

std::map<Key, Eigen::Matrix3d> Rotations(const std::map<Key, Pose3>& poses) {
  std::map<Key, Eigen::Matrix3d> R;
  for (const auto& [key, pose] : poses) R[key] = pose.R();
  return R;
}

void SetCounters(benchmark::State& state, const RobotSubgraph& robot) {
  state.counters["poses"] = robot.inner.num_poses();
  state.counters["separators"] = static_cast<double>(robot.separators.size());
}

// Stage 1: the chordal rotation relaxation, neighbours' rotations fixed.
void BM_SolveLocalRotations(benchmark::State& state) {
  const SphereTeam& team = Team(static_cast<int>(state.range(0)));
  const RobotSubgraph& robot = team.robots[kRobot];
  const auto current = Rotations(robot.inner.poses());
  const auto neighbours = Rotations(NeighbourPoses(team, robot));
  for (auto _ : state) {
    auto R = consensus::SolveLocalRotations(robot, {}, ChordalWeights::kInformation, current,
                                            neighbours);
    if (!R.ok()) state.SkipWithError(R.status().message().c_str());
    benchmark::DoNotOptimize(R);
  }
  SetCounters(state, robot);
}

// Stage 2: one Gauss-Newton step of the chordal pose problem at the current
// rotations, neighbours' corrections fixed (their translations, as after a
// stage 2 from zero).
void BM_SolveLocalPoseUpdates(benchmark::State& state) {
  const SphereTeam& team = Team(static_cast<int>(state.range(0)));
  const RobotSubgraph& robot = team.robots[kRobot];
  const auto neighbours = NeighbourPoses(team, robot);
  auto R = Rotations(robot.inner.poses());
  R.merge(Rotations(neighbours));
  std::map<Key, Vector6d> updates;
  for (const auto& [key, pose] : neighbours)
    updates[key] << pose.translation, Eigen::Vector3d::Zero();
  for (auto _ : state) {
    auto u =
        consensus::SolveLocalPoseUpdates(robot, {}, ChordalWeights::kInformation, R, {}, updates);
    if (!u.ok()) state.SkipWithError(u.status().message().c_str());
    benchmark::DoNotOptimize(u);
  }
  SetCounters(state, robot);
}

// Stage 3: the local Ceres solve, neighbours' poses fixed, with the agent's
// default budget of 10 iterations (AgentOptions::refine_local_iterations).
void BM_SolveLocalRefinement(benchmark::State& state) {
  const SphereTeam& team = Team(static_cast<int>(state.range(0)));
  const RobotSubgraph& robot = team.robots[kRobot];
  const auto neighbours = NeighbourPoses(team, robot);
  SolverOptions options;
  options.max_iterations = 10;
  int iterations = 0;
  for (auto _ : state) {
    auto result =
        consensus::SolveLocalRefinement(robot, {}, options, robot.inner.poses(), neighbours);
    if (!result.ok()) {
      state.SkipWithError(result.status().message().c_str());
      break;
    }
    iterations = result->iterations;
    benchmark::DoNotOptimize(result);
  }
  SetCounters(state, robot);
  state.counters["iterations"] = iterations;
}

BENCHMARK(BM_SolveLocalRotations)->Arg(20)->Arg(50)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SolveLocalPoseUpdates)->Arg(20)->Arg(50)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SolveLocalRefinement)->Arg(20)->Arg(50)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace cmap::benchmarks

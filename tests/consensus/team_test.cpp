#include "consensus/team.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <random>
#include <tuple>

#include "consensus/local_problem.h"
#include "consensus/partition.h"
#include "graph/chi2.h"
#include "graph/pose_graph_solver.h"
#include "io/g2o_io.h"
#include "test_paths.h"

namespace cmap::consensus {
namespace {

std::vector<RobotSubgraph> Blocks(int robots) {
  auto team = ReadMultiRobotFolder(
      testing::SharedData("multirobot_distributed_mapper/blocks_world/" + std::to_string(robots) + "robots").string());
  EXPECT_TRUE(team.ok()) << team.status().ToString();
  return team.ok() ? team->robots : std::vector<RobotSubgraph>{};
}

TeamOptions Dgs(double tolerance) {
  TeamOptions options;
  options.agent.mode = Mode::kDgs;
  options.agent.weights = ChordalWeights::kUnit;
  options.agent.rotation_change_tolerance = tolerance;
  options.agent.pose_change_tolerance = tolerance;
  return options;
}

// One agent holding the whole graph solves both DGS stages exactly: the
// centralised two-stage estimate.
PoseGraph CentralisedTwoStageEstimate(const std::vector<RobotSubgraph>& team) {
  RobotSubgraph one;
  one.inner = *MergeSubgraphs(team);
  auto result = RunTeam({one}, Dgs(1e-9));
  EXPECT_TRUE(result.ok()) << result.status().ToString();
  return result.ok() ? result->estimate : PoseGraph{};
}
double CentralisedTwoStage(const std::vector<RobotSubgraph>& team) {
  return ChordalCost(CentralisedTwoStageEstimate(team));
}

TEST(Team, DgsMatchesTheCentralisedTwoStageEstimateOnBlocksWorld) {
  for (int robots : {4}) {
    const auto team = Blocks(robots);
    const double central = CentralisedTwoStage(team);
    auto result = RunTeam(team, Dgs(1e-5));
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    EXPECT_TRUE(result->converged);
    EXPECT_NEAR(ChordalCost(result->estimate), central, 1e-3 * central) << robots << " robots";
  }
}

// The larger teams. DGS minimises the chordal cost, which must match within
// 1e-3; the g2o chi2 of the two estimates must too, but at distributed-mapper's
// default threshold (1e-2) it is 1.2e-3 off on 49 robots, and the 1e-3 threshold
// takes about 50 s there (docs/BENCHMARKS.md), so 49 robots get 2e-3 on chi2.
TEST(Team, DgsMatchesTheCentralisedTwoStageEstimateOnSixteenAndFortyNineRobots) {
  for (auto [robots, threshold, chi2_tolerance] : {std::tuple{16, 1e-3, 1e-3}, std::tuple{49, 1e-2, 2e-3}}) {
    const auto team = Blocks(robots);
    const PoseGraph central = CentralisedTwoStageEstimate(team);
    auto result = RunTeam(team, Dgs(threshold));
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    EXPECT_TRUE(result->converged) << robots << " robots";
    const double chordal = ChordalCost(central), chi2 = GraphChi2(central);
    EXPECT_NEAR(ChordalCost(result->estimate), chordal, 1e-3 * chordal) << robots << " robots";
    EXPECT_NEAR(GraphChi2(result->estimate), chi2, chi2_tolerance * chi2) << robots << " robots";
  }
}

TEST(Team, DgsLandsOnDistributedMappersFiguresForFourRobots) {
  // distributed-mapper's own results (issue 3): 1e-2 -> 3.24026, 1e-3 -> 3.23739.
  const auto team = Blocks(4);
  EXPECT_NEAR(ChordalCost(*MergeSubgraphs(team)), 25.4354, 1e-4);
  for (auto [tolerance, reference] : {std::pair{1e-2, 3.24026}, std::pair{1e-3, 3.23739}}) {
    auto result = RunTeam(team, Dgs(tolerance));
    ASSERT_TRUE(result.ok());
    EXPECT_NEAR(ChordalCost(result->estimate), reference, 5e-3 * reference) << tolerance;
  }
}

TeamOptions Full() {
  TeamOptions options;
  options.agent.rotation_change_tolerance = 1e-1;
  options.agent.pose_change_tolerance = 1e-1;
  options.agent.refine_step_m = 1e-3;
  return options;
}

// Stage 3 as block Gauss-Seidel alone, without the coarse sweeps Full()
// has by default.
TeamOptions FullWithoutCoarse() {
  TeamOptions options = Full();
  options.agent.coarse_interval = 0;
  return options;
}

double CentralChi2(const std::vector<RobotSubgraph>& team) {
  PoseGraph central = *MergeSubgraphs(team);
  const SolverSummary s = SolvePoseGraph(SolverOptions{}, &central);
  EXPECT_TRUE(s.ok()) << s.message;
  return s.final_chi2;
}

TEST(Team, FullModeReachesTheCentralisedOptimum) {
  const auto blocks = Blocks(4);
  auto grid = ReadG2o(testing::SharedData("pgo3d_benchmarks/smallGrid3D.g2o").string());
  ASSERT_TRUE(grid.ok());
  const auto grid_team = *SplitContiguous(grid->graph, 2);
  for (const auto* team : {&blocks, &grid_team}) {
    const double central = CentralChi2(*team);
    auto result = RunTeam(*team, Full());
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    EXPECT_TRUE(result->converged);
    const double gap = (GraphChi2(result->estimate) - central) / central;
    EXPECT_LE(gap, 1e-4);
    EXPECT_GE(gap, -1e-9) << "below the centralised optimum: the costs disagree";
  }
}

// Attitude priors on every vertex of every robot (each vertex's up from the
// centralised optimum without them, turned by 0.01 rad about a random
// horizontal axis, sigma 0.01 rad): unary terms each agent holds alone, so
// the distributed optimum still reaches the centralised one, priors included.
TEST(Team, FullModeWithAttitudePriorsReachesTheCentralisedOptimum) {
  std::vector<RobotSubgraph> team = Blocks(4);
  PoseGraph reference = *MergeSubgraphs(team);
  ASSERT_TRUE(SolvePoseGraph(SolverOptions{}, &reference).ok());
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (RobotSubgraph& sub : team) {
    for (const auto& [key, pose] : sub.inner.poses()) {
      const Eigen::Vector3d up = reference.pose(key).rotation.conjugate() * Eigen::Vector3d::UnitZ();
      const double a = angle(rng);
      const Eigen::Vector3d axis = up.unitOrthogonal() * std::cos(a) + up.cross(up.unitOrthogonal()) * std::sin(a);
      const Eigen::Vector3d measured = Eigen::AngleAxisd(0.01, axis) * up;
      ASSERT_TRUE(sub.inner.AddAttitudePrior({key, measured, 1e4}).ok());
    }
  }
  const double central = CentralChi2(team);
  auto result = RunTeam(team, Full());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_TRUE(result->converged);
  EXPECT_EQ(result->estimate.attitude_priors().size(), reference.poses().size());
  const double gap = (GraphChi2(result->estimate) - central) / central;
  EXPECT_LE(gap, 1e-4);
  EXPECT_GE(gap, -1e-9) << "below the centralised optimum: the costs disagree";
}

// Steps every agent on one bus until all have finished their round.
void RunUntilDone(InProcessBus& bus, std::vector<std::unique_ptr<Agent>>& agents, double* t) {
  const double cap = *t + 1000.0;
  auto done = [&] {
    return std::all_of(agents.begin(), agents.end(), [](const auto& a) { return a->done(); }) && bus.Idle();
  };
  while (!done() && *t < cap) {
    bus.SetTime(*t);
    for (auto& a : agents) a->Step(*t);
    *t += 1e-3;
  }
}

struct TwoRounds {
  std::vector<AgentSummary> round2;
  double gap = 0.0;
};

// Round 1 on blocks_world/4robots without one separator between robots 0
// and 1; then both learn it (as team matching delivers one) and round 2 runs.
TwoRounds RunWithALateSeparator(bool warm_start) {
  std::vector<RobotSubgraph> team = Blocks(4);
  const double central = CentralChi2(team);
  auto late = std::find_if(team[0].separators.begin(), team[0].separators.end(),
                           [](const PoseConstraint& c) { return KeyRobot(c.to) == 1 || KeyRobot(c.from) == 1; });
  EXPECT_NE(late, team[0].separators.end());
  const PoseConstraint separator = *late;
  team[0].separators.erase(late);
  auto& other = team[1].separators;
  const auto before = other.size();
  other.erase(std::remove_if(other.begin(), other.end(),
                             [&](const PoseConstraint& c) { return c.from == separator.from && c.to == separator.to; }),
              other.end());
  EXPECT_EQ(other.size() + 1, before) << "robot 1 holds the same separator";

  TeamOptions options = Full();
  options.agent.warm_start_rounds = warm_start;
  InProcessBus bus({0, 1, 2, 3});
  std::vector<std::unique_ptr<Agent>> agents;
  for (const auto& sub : team) {
    auto agent = Agent::Create(sub, options.agent, bus.Endpoint(sub.robot));
    EXPECT_TRUE(agent.ok()) << agent.status().ToString();
    agents.push_back(std::move(*agent));
  }
  double t = 0.0;
  RunUntilDone(bus, agents, &t);
  for (const auto& a : agents) EXPECT_EQ(a->summary().termination, Termination::kConverged);
  EXPECT_TRUE(agents[0]->AddSeparator(separator).ok());
  EXPECT_TRUE(agents[1]->AddSeparator(separator).ok());
  RunUntilDone(bus, agents, &t);

  TwoRounds out;
  std::vector<RobotSubgraph> final_team;
  for (const auto& a : agents) {
    out.round2.push_back(a->summary());
    RobotSubgraph sub = a->problem();
    for (const auto& [key, pose] : a->estimate()) EXPECT_TRUE(sub.inner.SetPose(key, pose).ok());
    final_team.push_back(std::move(sub));
  }
  out.gap = (GraphChi2(*MergeTeam(final_team)) - central) / central;
  return out;
}

TEST(Team, ARoundAfterARefinedOneStartsAtStageThree) {
  const TwoRounds warm = RunWithALateSeparator(true);
  for (const auto& a : warm.round2) {
    EXPECT_EQ(a.round, 2u);
    EXPECT_EQ(a.termination, Termination::kConverged);
    EXPECT_EQ(a.sweeps_rotation, 0);
    EXPECT_EQ(a.sweeps_pose, 0);
    EXPECT_GT(a.sweeps_refine, 0);
  }
  EXPECT_LE(warm.gap, 1e-4);
  EXPECT_GE(warm.gap, -1e-9);

  const TwoRounds cold = RunWithALateSeparator(false);
  for (const auto& a : cold.round2) EXPECT_GT(a.sweeps_rotation, 0) << "the option must switch it off";
  EXPECT_LE(cold.gap, 1e-4);
  EXPECT_LT(warm.round2[0].sweeps_refine, cold.round2[0].sweeps_refine)
      << "starting from the refined estimate should need fewer refinement sweeps";
}

// Online mode: one robot has driven less when round 1 runs; its newest
// vertices (no separator touches them) arrive with Extend, and round 2 ends
// on the optimum of the whole graph.
TEST(Team, AnAgentThatGrowsItsGraphReachesTheWholeGraphsOptimum) {
  std::vector<RobotSubgraph> team = Blocks(4);
  const double central = CentralChi2(team);
  // The robot with the longest tail of vertices after its last separator.
  std::size_t r = 0;
  std::map<Key, Pose3> later;
  for (std::size_t i = 0; i < team.size(); ++i) {
    std::set<Key> on_separators;
    for (const auto& c : team[i].separators) on_separators.insert(team[i].inner.HasPose(c.from) ? c.from : c.to);
    std::map<Key, Pose3> tail;
    const auto& poses = team[i].inner.poses();
    for (auto it = poses.rbegin(); it != poses.rend() && !on_separators.count(it->first); ++it) tail.insert(*it);
    if (tail.size() > later.size()) r = i, later = std::move(tail);
  }
  ASSERT_GE(later.size(), 1u);
  PoseGraph first_part;
  std::vector<PoseConstraint> later_edges;
  for (const auto& [key, pose] : team[r].inner.poses()) {
    if (!later.count(key)) {
      ASSERT_TRUE(first_part.AddPose(key, pose).ok());
    }
  }
  for (const auto& c : team[r].inner.constraints()) {
    if (later.count(c.from) || later.count(c.to)) {
      later_edges.push_back(c);
    } else {
      ASSERT_TRUE(first_part.AddConstraint(c).ok());
    }
  }
  team[r].inner = first_part;

  const TeamOptions options = Full();
  InProcessBus bus({0, 1, 2, 3});
  std::vector<std::unique_ptr<Agent>> agents;
  for (const auto& sub : team) {
    auto agent = Agent::Create(sub, options.agent, bus.Endpoint(sub.robot));
    ASSERT_TRUE(agent.ok()) << agent.status().ToString();
    agents.push_back(std::move(*agent));
  }
  double t = 0.0;
  RunUntilDone(bus, agents, &t);
  // Refused, and nothing changed: another robot's vertex, a vertex it has,
  // an edge to a vertex nobody added.
  const int poses_before = agents[r]->problem().inner.num_poses();
  EXPECT_FALSE(agents[r]->Extend({{MakeKey(static_cast<RobotId>((r + 1) % 4), 999), Pose3()}}, {}).ok());
  EXPECT_FALSE(agents[r]->Extend({{agents[r]->estimate().begin()->first, Pose3()}}, {}).ok());
  EXPECT_FALSE(agents[r]->Extend({}, later_edges).ok());
  EXPECT_EQ(agents[r]->problem().inner.num_poses(), poses_before);
  ASSERT_TRUE(agents[r]->Extend(later, later_edges).ok());
  EXPECT_FALSE(agents[r]->done()) << "a grown graph starts a round";
  RunUntilDone(bus, agents, &t);

  std::vector<RobotSubgraph> final_team;
  for (const auto& a : agents) {
    EXPECT_EQ(a->summary().termination, Termination::kConverged);
    RobotSubgraph sub = a->problem();
    for (const auto& [key, pose] : a->estimate()) EXPECT_TRUE(sub.inner.SetPose(key, pose).ok());
    final_team.push_back(std::move(sub));
  }
  EXPECT_EQ(final_team[r].inner.num_poses(), poses_before + static_cast<int>(later.size()));
  const double gap = (GraphChi2(*MergeTeam(final_team)) - central) / central;
  EXPECT_LE(gap, 1e-4);
  EXPECT_GE(gap, -1e-9);
}

TEST(Team, DgsGivesTheSameResultUnderDelayedReorderedAndDuplicatedMessages) {
  const auto team = Blocks(4);
  auto clean = RunTeam(team, Dgs(1e-2));
  TeamOptions faulty = Dgs(1e-2);
  faulty.faults = {0.0, 0.02, 0.3, 0.0, 42};  // delays up to 20 ms reorder messages
  auto noisy = RunTeam(team, faulty);
  ASSERT_TRUE(clean.ok() && noisy.ok());
  EXPECT_TRUE(noisy->converged);
  EXPECT_EQ(clean->sweeps_rotation, noisy->sweeps_rotation);
  EXPECT_EQ(clean->sweeps_pose, noisy->sweeps_pose);
  const double a = ChordalCost(clean->estimate), b = ChordalCost(noisy->estimate);
  EXPECT_NEAR(a, b, 1e-12 * a);
  EXPECT_GT(noisy->simulated_s, clean->simulated_s);  // the delays were real
}

TEST(Team, FullModeGivesTheSameResultUnderDelayedReorderedAndDuplicatedMessages) {
  const auto team = Blocks(4);
  for (const TeamOptions& options : {FullWithoutCoarse(), Full()}) {
    const bool coarse = options.agent.coarse_interval > 0;
    auto clean = RunTeam(team, options);
    TeamOptions faulty = options;
    faulty.faults = {0.0, 0.02, 0.3, 0.0, 7};
    auto noisy = RunTeam(team, faulty);
    ASSERT_TRUE(clean.ok() && noisy.ok()) << noisy.status().ToString();
    EXPECT_TRUE(noisy->converged) << coarse;
    EXPECT_EQ(clean->sweeps_refine, noisy->sweeps_refine) << coarse;
    EXPECT_EQ(clean->sweeps_coarse, noisy->sweeps_coarse) << coarse;
    const double a = GraphChi2(clean->estimate), b = GraphChi2(noisy->estimate);
    EXPECT_NEAR(a, b, 1e-9 * a) << coarse;
  }
}

// The soft inter-robot modes that block Gauss-Seidel crawls along: with
// coarse sweeps blocks_world/16robots needs about a tenth of the refine
// sweeps (docs/BENCHMARKS.md: 51 against 513) and ends nearer the optimum.
TEST(Team, CoarseSweepsReachTheOptimumInFewerSweeps) {
  const auto team = Blocks(16);
  PoseGraph central = *MergeTeam(team);
  ASSERT_TRUE(SolvePoseGraph(SolverOptions{}, &central).ok());
  const double optimum = GraphChi2(central);
  auto plain = RunTeam(team, FullWithoutCoarse());
  auto coarse = RunTeam(team, Full());
  ASSERT_TRUE(plain.ok() && coarse.ok()) << coarse.status().ToString();
  EXPECT_TRUE(coarse->converged);
  EXPECT_GT(coarse->sweeps_coarse, 0);
  EXPECT_LT(coarse->sweeps_refine, plain->sweeps_refine / 3);
  const double gap = (GraphChi2(coarse->estimate) - optimum) / optimum;
  EXPECT_LE(gap, 1e-5);
  EXPECT_GE(gap, -1e-9) << "below the centralised optimum: the costs disagree";
  double worst = 0.0;
  for (const auto& [key, pose] : central.poses())
    worst = std::max(worst, TranslationDistance(pose, coarse->estimate.pose(key)));
  EXPECT_LT(worst, 0.01) << "largest pose error vs centralised (m)";
}

// Lost messages only delay a sweep until the resend: every solve still sees
// exactly the neighbour values of the loss-free run, so the result is the same.
TEST(Team, GivesTheSameResultWhenFivePercentOfMessagesAreLost) {
  const auto team = Blocks(4);
  for (TeamOptions options : {Dgs(1e-2), FullWithoutCoarse(), Full()}) {
    auto clean = RunTeam(team, options);
    options.faults = {0.0, 0.005, 0.0, 0.05, 11};
    auto lossy = RunTeam(team, options);
    const char* mode = options.agent.mode == Mode::kDgs ? "dgs"
                       : options.agent.coarse_interval > 0 ? "full+coarse" : "full";
    ASSERT_TRUE(clean.ok() && lossy.ok()) << mode << ": " << lossy.status().ToString();
    EXPECT_TRUE(lossy->converged) << mode;
    EXPECT_EQ(clean->sweeps_rotation, lossy->sweeps_rotation) << mode;
    EXPECT_EQ(clean->sweeps_pose, lossy->sweeps_pose) << mode;
    EXPECT_EQ(clean->sweeps_refine, lossy->sweeps_refine) << mode;
    EXPECT_EQ(clean->sweeps_coarse, lossy->sweeps_coarse) << mode;
    const double a = GraphChi2(clean->estimate), b = GraphChi2(lossy->estimate);
    EXPECT_NEAR(a, b, 1e-9 * a) << mode;
  }
}

// The agents of a tick see the same bus state and post in robot order, so
// stepping them side by side changes nothing, not even the last bit, also
// under a seeded schedule of delays, duplicates and losses.
TEST(Team, StepsAgentsInParallelWithBitIdenticalResults) {
  const auto team = Blocks(4);
  TaskPool pool(3);
  for (TeamOptions options : {Dgs(1e-2), Full()}) {
    options.faults = {0.0, 0.02, 0.3, 0.05, 5};
    auto serial = RunTeam(team, options);
    options.pool = &pool;
    auto parallel = RunTeam(team, options);
    ASSERT_TRUE(serial.ok() && parallel.ok()) << parallel.status().ToString();
    EXPECT_TRUE(parallel->converged);
    EXPECT_EQ(serial->sweeps_rotation, parallel->sweeps_rotation);
    EXPECT_EQ(serial->sweeps_pose, parallel->sweeps_pose);
    EXPECT_EQ(serial->sweeps_refine, parallel->sweeps_refine);
    EXPECT_EQ(serial->sweeps_coarse, parallel->sweeps_coarse);
    EXPECT_EQ(serial->bytes_total, parallel->bytes_total);
    EXPECT_EQ(serial->simulated_s, parallel->simulated_s);
    for (const auto& [key, pose] : serial->estimate.poses()) {
      const Pose3& other = parallel->estimate.pose(key);
      ASSERT_EQ(pose.translation, other.translation) << KeyToString(key);
      ASSERT_EQ(pose.rotation.coeffs(), other.rotation.coeffs()) << KeyToString(key);
    }
  }
}

TEST(TaskPool, RunsEveryTaskOnceAndWaitsForAll) {
  for (int threads : {1, 2, 4}) {
    TaskPool pool(threads);
    EXPECT_EQ(pool.num_threads(), threads);
    for (int n : {0, 1, 3, 50}) {
      std::vector<std::atomic<int>> calls(static_cast<std::size_t>(n));
      pool.ParallelFor(n, [&](int i) { ++calls[static_cast<std::size_t>(i)]; });
      for (const auto& c : calls) EXPECT_EQ(c.load(), 1) << threads << " threads, " << n << " tasks";
    }
  }
}

// The survivors' result against the centralised optimum of SurvivorsGraph,
// as a relative chi2 gap. With `held`, robot `dead`'s separator vertices
// stay at its last estimate (what it published before it died), and they
// and the gauge holder's anchor (the lowest live robot's lowest vertex, as
// the agents fix it) pin the frame, so the reference fixes that anchor at
// the team's value too; without, the graph is gauge-free.
double SurvivorsGap(const std::vector<RobotSubgraph>& team, const TeamResult& result, RobotId dead,
                    bool held) {
  std::map<Key, Pose3> last;
  for (const auto& [key, pose] : result.estimate.poses()) {
    if (held && KeyRobot(key) == dead) last[key] = pose;
  }
  auto graph = SurvivorsGraph(team, {dead}, last);
  EXPECT_TRUE(graph.ok()) << graph.status().ToString();
  if (!graph.ok()) return 1.0;
  for (const auto& [key, pose] : std::map<Key, Pose3>(graph->poses())) {
    if (graph->IsFixed(key)) continue;
    EXPECT_TRUE(graph->SetPose(key, result.estimate.pose(key)).ok());
  }
  if (held) {
    const RobotSubgraph* holder = nullptr;
    for (const auto& sub : team) {
      if (sub.robot != dead && (!holder || sub.robot < holder->robot)) holder = &sub;
    }
    EXPECT_TRUE(graph->SetFixed(holder->inner.poses().begin()->first).ok());
  }
  const double at_result = GraphChi2(*graph);
  PoseGraph central = *graph;
  const SolverSummary solved = SolvePoseGraph(SolverOptions{}, &central);
  EXPECT_TRUE(solved.ok()) << solved.message;
  return (at_result - solved.final_chi2) / solved.final_chi2;
}

TEST(Team, SurvivorsGraphDropsTheDeadRobotAndItsSeparators) {
  const auto team = Blocks(4);
  std::size_t to_3 = 0, survivors_poses = 0, survivors_inner = 0, between_survivors = 0;
  for (const auto& sub : team) {
    if (sub.robot == 3) continue;
    survivors_poses += static_cast<std::size_t>(sub.inner.num_poses());
    survivors_inner += sub.inner.constraints().size();
    for (const auto& c : sub.separators)
      (KeyRobot(c.from) == 3 || KeyRobot(c.to) == 3 ? to_3 : between_survivors)++;
  }
  ASSERT_GT(to_3, 0u);
  auto graph = SurvivorsGraph(team, {3});
  ASSERT_TRUE(graph.ok()) << graph.status().ToString();
  EXPECT_EQ(static_cast<std::size_t>(graph->num_poses()), survivors_poses);
  // Separators between two survivors are held by both and merged once.
  EXPECT_EQ(graph->constraints().size(), survivors_inner + between_survivors / 2);
  for (const auto& [key, pose] : graph->poses()) EXPECT_NE(KeyRobot(key), 3) << KeyToString(key);
  EXPECT_TRUE(graph->fixed().empty());

  // Held poses of the dead robot come back as fixed vertices with their separators.
  const PoseConstraint* one = nullptr;
  for (const auto& sub : team) {
    for (const auto& c : sub.separators) {
      if (sub.robot != 3 && (KeyRobot(c.from) == 3 || KeyRobot(c.to) == 3)) one = &c;
    }
  }
  ASSERT_NE(one, nullptr);
  const Key far = KeyRobot(one->from) == 3 ? one->from : one->to;
  const Pose3 at(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 2, 3));
  auto with_held = SurvivorsGraph(team, {3}, {{far, at}});
  ASSERT_TRUE(with_held.ok()) << with_held.status().ToString();
  EXPECT_EQ(with_held->num_poses(), graph->num_poses() + 1);
  EXPECT_TRUE(with_held->IsFixed(far));
  EXPECT_EQ(with_held->pose(far).translation, at.translation);
  EXPECT_GT(with_held->constraints().size(), graph->constraints().size());
  // Nobody dead: MergeTeam.
  EXPECT_EQ(SurvivorsGraph(team, {})->constraints().size(), MergeTeam(team)->constraints().size());
}

TEST(Team, AgentsCarryOnWhenARobotDiesMidSolve) {
  const auto team = Blocks(4);
  TeamOptions options = Full();
  options.agent.silence_timeout_s = 0.5;
  options.kill_at_s[3] = 0.02;  // early: in its first stage-3 sweep
  auto result = RunTeam(team, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_FALSE(result->alive[3]);
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(result->agents[r].termination, Termination::kPeerLost) << r;
  }
  // Robot 3 got to its first stage-3 sweep and published its poses, and the
  // survivors go on with them: they reach the optimum of their graph with
  // those held fixed, within the sweep cap.
  for (int r = 0; r < 3; ++r)
    EXPECT_LT(result->agents[r].sweeps_refine, options.agent.max_sweeps_per_phase) << r;
  const double gap = SurvivorsGap(team, *result, 3, true);
  EXPECT_LE(gap, 1e-4);
  EXPECT_GE(gap, -1e-9) << "below the survivors' optimum: the reference is wrong";
}

// The middle robot of a chain of three dies in stage 1, before it sends a
// pose: its neighbours keep its rotations for the rest of stage 1, but from
// stage 2 on nothing links them, and the far one, which held no gauge, takes
// one of its own (Agent::HoldsGauge). The survivors reach the optimum of
// their graph without robot 1's separators.
TEST(Team, SurvivorsCutApartByADeathEachHoldAGauge) {
  auto full = ReadG2o(testing::SharedData("multirobot_distributed_mapper/blocks_world/4robots/fullGraph.g2o").string());
  ASSERT_TRUE(full.ok()) << full.status().ToString();
  const auto team = *SplitContiguous(full->graph, 3);
  TeamOptions options;  // the peers' defaults
  options.agent.silence_timeout_s = 0.5;
  for (double kill_s : {0.003, 0.006, 0.012}) {
    options.kill_at_s[1] = kill_s;
    auto result = RunTeam(team, options);
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    ASSERT_FALSE(result->alive[1]);
    if (result->agents[1].sweeps_rotation < 1 || result->agents[1].sweeps_pose > 0) continue;
    for (RobotId r : {0, 2}) EXPECT_EQ(result->agents[r].termination, Termination::kPeerLost) << r;
    const double gap = SurvivorsGap(team, *result, 1, false);
    EXPECT_LE(gap, 1e-4) << "killed at " << kill_s << " s";
    EXPECT_GE(gap, -1e-9) << "below the survivors' optimum: the reference is wrong";
    return;
  }
  FAIL() << "no kill time left robot 1 dead inside stage 1";
}

// A robot dying during stage 3: the coarse sweeps carry on over the live set.
TEST(Team, CoarseSweepsCarryOnWhenARobotDiesInStageThree) {
  const auto team = Blocks(4);
  TeamOptions options = Full();
  auto clean = RunTeam(team, options);
  ASSERT_TRUE(clean.ok());
  options.agent.silence_timeout_s = 0.5;
  options.kill_at_s[3] = 0.7 * clean->simulated_s;  // stage 3 is most of the run
  auto result = RunTeam(team, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_FALSE(result->alive[3]);
  EXPECT_GT(result->agents[3].sweeps_coarse, 0) << "died before stage 3";
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(result->agents[r].termination, Termination::kPeerLost) << r;
    EXPECT_GT(result->agents[r].sweeps_coarse, result->agents[3].sweeps_coarse) << r;
  }
  // The survivors go on with robot 3's last estimates of its separator
  // vertices: they reach the optimum of their graph with those held fixed.
  for (int r = 0; r < 3; ++r)
    EXPECT_LT(result->agents[r].sweeps_refine, options.agent.max_sweeps_per_phase) << r;
  const double gap = SurvivorsGap(team, *result, 3, true);
  EXPECT_LE(gap, 1e-4);
  EXPECT_GE(gap, -1e-9) << "below the survivors' optimum: the reference is wrong";
}

// PEER_LOST claims the survivors converged; a stage that hit its cap says
// NO_CONVERGENCE instead, lost robot or not.
TEST(Team, SurvivorsThatHitTheSweepCapReportNoConvergence) {
  const auto team = Blocks(4);
  TeamOptions options = Full();
  options.agent.silence_timeout_s = 0.5;
  options.agent.max_sweeps_per_phase = 8;  // far fewer than stage 3 needs here
  options.kill_at_s[3] = 0.02;
  auto result = RunTeam(team, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_FALSE(result->converged);
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(result->agents[r].termination, Termination::kNoConvergence)
        << r << ": " << TerminationName(result->agents[r].termination);
  }
}

TEST(Team, AnAgentWithNoSeparatorsSolvesItsOwnGraph) {
  auto grid = ReadG2o(testing::SharedData("pgo3d_benchmarks/tinyGrid3D.g2o").string());
  ASSERT_TRUE(grid.ok());
  auto split = *SplitContiguous(grid->graph, 1);
  std::vector<RobotSubgraph> team = Blocks(2);
  split[0].robot = 2;
  RobotSubgraph loner;
  loner.robot = 2;
  for (const auto& [k, p] : split[0].inner.poses()) ASSERT_TRUE(loner.inner.AddPose(MakeKey(2, KeyIndex(k)), p).ok());
  for (auto c : split[0].inner.constraints()) {
    c.from = MakeKey(2, KeyIndex(c.from));
    c.to = MakeKey(2, KeyIndex(c.to));
    ASSERT_TRUE(loner.inner.AddConstraint(c).ok());
  }
  team.push_back(loner);
  auto result = RunTeam(team, Full());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_TRUE(result->converged);
  double loner_chi2 = 0;
  for (const auto& c : loner.inner.constraints())
    loner_chi2 += ConstraintChi2(c, result->estimate.pose(c.from), result->estimate.pose(c.to));
  EXPECT_NEAR(loner_chi2, 6.727882, 1e-3 * 6.727882);  // tinyGrid3D's optimum
}

TEST(Team, MergeKeepsParallelSeparatorsOnce) {
  PoseGraph graph;  // two vertices joined by two different constraints, as in cubicle
  ASSERT_TRUE(graph.AddPose(0, Pose3()).ok());
  ASSERT_TRUE(graph.AddPose(1, Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0))).ok());
  PoseConstraint c;
  c.from = 0;
  c.to = 1;
  c.T_from_to = Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0));
  c.information = Matrix6d::Identity();
  ASSERT_TRUE(graph.AddConstraint(c).ok());
  c.T_from_to.translation.x() = 1.1;
  ASSERT_TRUE(graph.AddConstraint(c).ok());
  const auto team = *SplitContiguous(graph, 2);
  ASSERT_EQ(team[0].separators.size(), 2u);
  EXPECT_FALSE(MergeSubgraphs(team).ok());  // why MergeTeam exists
  auto merged = MergeTeam(team);
  ASSERT_TRUE(merged.ok()) << merged.status().ToString();
  EXPECT_EQ(merged->constraints().size(), 2u);
  EXPECT_NEAR(GraphChi2(*merged), GraphChi2(graph), 1e-12);
}

TEST(Team, SeparatorNamingAnUnknownRobotIsRejected) {
  auto team = Blocks(2);
  PoseConstraint bad = team[0].separators.front();
  // Point the far end at a key whose top byte names no robot.
  (team[0].inner.HasPose(bad.from) ? bad.to : bad.from) = (Key{'#'} << 56) | 3;
  team[0].separators.push_back(bad);
  auto result = RunTeam(team, Full());
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.status().message().find("unknown robot"), std::string::npos) << result.status().message();
}

TEST(Team, ASeparatorWithAnIndefiniteInformationIsRefusedAtCreation) {
  auto team = Blocks(2);
  PoseConstraint bad = team[0].separators.front();
  bad.information(2, 2) = -1.0;
  team[0].separators.push_back(bad);
  InProcessBus bus({0, 1});
  auto agent = Agent::Create(team[0], Full().agent, bus.Endpoint(0));
  ASSERT_FALSE(agent.ok());
  EXPECT_NE(agent.status().message().find("separator"), std::string::npos) << agent.status().message();
}

// `loss` on separators and loop closures, least squares on the rest.
SolverOptions OnSeparatorsAndLoopClosures(const RobustLoss& loss) {
  SolverOptions losses;
  losses.separator_loss = losses.loop_closure_loss = loss;
  return losses;
}

PoseGraph SolvedCentrally(PoseGraph graph, const SolverOptions& losses) {
  const SolverSummary solved = SolvePoseGraph(losses, &graph);
  EXPECT_TRUE(solved.ok()) << solved.message;
  return graph;
}

TeamOptions FullWith(const SolverOptions& losses) {
  TeamOptions options = Full();
  options.agent.local_solver.separator_loss = losses.separator_loss;
  options.agent.local_solver.loop_closure_loss = losses.loop_closure_loss;
  return options;
}

// A robust kernel on separators and loop closures changes the objective,
// not the agreement. Huber is convex: the distributed result reaches the
// centralised optimum of the same robust objective. Cauchy is not, and the
// two may settle in different minima (the distributed one was 0.3 % lower
// here): its result must be a minimum of that objective (a centralised solve
// started from it gains under 1e-4) and no worse than the centralised one.
TEST(Team, FullModeWithARobustKernelReachesTheCentralisedRobustOptimum) {
  const auto team = Blocks(4);
  // Scales well below blocks_world's per-constraint chi2 at its optimum, so both kernels bite.
  for (const char* kernel : {"huber:0.05", "cauchy:0.05"}) {
    const RobustLoss loss = *RobustLoss::Parse(kernel);
    const SolverOptions losses = OnSeparatorsAndLoopClosures(loss);
    const PoseGraph central = SolvedCentrally(*MergeSubgraphs(team), losses);
    const double reference = GraphRobustCost(central, losses);
    EXPECT_LT(reference, 0.8 * GraphChi2(central)) << kernel << ": the kernel should bite";
    auto result = RunTeam(team, FullWith(losses));
    ASSERT_TRUE(result.ok()) << result.status().ToString();
    EXPECT_TRUE(result->converged) << kernel;
    const double cost = GraphRobustCost(result->estimate, losses);
    const double gap = (cost - reference) / reference;
    EXPECT_LE(gap, 1e-4) << kernel;
    if (loss.type == RobustLoss::Type::kHuber) {
      EXPECT_GE(gap, -1e-9) << kernel << ": below the convex optimum, so the costs disagree";
      continue;
    }
    PoseGraph polished = result->estimate;
    SolverOptions from_here = losses;
    from_here.initial_guess = InitialGuess::kFile;
    ASSERT_TRUE(SolvePoseGraph(from_here, &polished).ok());
    EXPECT_LE((cost - GraphRobustCost(polished, losses)) / cost, 1e-4) << kernel << ": not a minimum";
  }
}

// Truncated least squares at the chi2_6 99 % quantile (c = 4.1), graduated
// over the refine sweeps: on the clean team the distributed result reaches
// the centralised GNC solve of the same objective.
TEST(Team, GncTlsOnACleanTeamReachesTheCentralisedOptimumOfTheSameObjective) {
  const auto team = Blocks(4);
  const SolverOptions losses = OnSeparatorsAndLoopClosures(*RobustLoss::Parse("gnc-tls:4.1"));
  const double reference = GraphRobustCost(SolvedCentrally(*MergeSubgraphs(team), losses), losses);
  auto result = RunTeam(team, FullWith(losses));
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_TRUE(result->converged);
  const int levels = losses.gnc.Levels();
  EXPECT_GE(result->sweeps_refine, 2 * levels + 2) << "stage 3 ended before GNC reached TLS";
  const double gap = (GraphRobustCost(result->estimate, losses) - reference) / reference;
  EXPECT_LE(gap, 1e-4) << "distributed " << GraphRobustCost(result->estimate, losses) << " centralised " << reference;
  EXPECT_GE(gap, -1e-4);
}

// Five false separators (36 m and 0.8 rad off true ones, with the true
// ones' information) bend the least-squares team; with gnc-tls the
// distributed team ends where the clean team's optimum is, and on the same
// objective as the centralised GNC solve of the spoiled graph. blocks_world's
// information is the identity, so a false separator a few metres off is
// cheaper to bend the team to than to truncate, under TLS as well; and one
// given 100 times the inliers' information outweighs them in GNC's first,
// nearly L1 surrogates, which then settle in a bent minimum (tried: the
// centralised GNC ended at 2.7 times the clean TLS cost).
TEST(Team, GncTlsLeavesFalseSeparatorsNoPull) {
  std::vector<RobotSubgraph> team = Blocks(4);
  PoseGraph clean = *MergeSubgraphs(team);
  ASSERT_TRUE(SolvePoseGraph(SolverOptions{}, &clean).ok());
  const Pose3 offset(Eigen::Quaterniond(Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(30.0, -20.0, 5.0));
  int added = 0;
  for (int owner : {0, 1, 2}) {
    for (int k = 0; k < 2 && added < 5; ++k) {
      PoseConstraint wrong = team[owner].separators.at(3 * k);
      wrong.T_from_to = wrong.T_from_to * offset;
      Key& far = team[owner].inner.HasPose(wrong.from) ? wrong.to : wrong.from;
      const bool next_exists = std::any_of(team.begin(), team.end(), [&](const RobotSubgraph& sub) { return sub.inner.HasPose(far + 1); });
      far = next_exists ? far + 1 : far - 1;  // a vertex pair of its own
      for (RobotSubgraph& sub : team)
        if (sub.inner.HasPose(wrong.from) || sub.inner.HasPose(wrong.to)) sub.separators.push_back(wrong);
      ++added;
    }
  }
  ASSERT_EQ(added, 5);
  const SolverOptions losses = OnSeparatorsAndLoopClosures(*RobustLoss::Parse("gnc-tls:4.1"));
  auto merged = MergeTeam(team);
  ASSERT_TRUE(merged.ok()) << merged.status().ToString();
  const PoseGraph central = SolvedCentrally(*merged, losses);
  const double reference = GraphRobustCost(central, losses);
  auto bent = RunTeam(team, Full());
  ASSERT_TRUE(bent.ok()) << bent.status().ToString();
  auto result = RunTeam(team, FullWith(losses));
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_TRUE(result->converged);
  auto worst_from_clean = [&](const PoseGraph& g) {
    double worst = 0;
    for (const auto& [key, pose] : clean.poses()) worst = std::max(worst, TranslationDistance(pose, g.pose(key)));
    return worst;
  };
  EXPECT_GT(worst_from_clean(bent->estimate), 0.1) << "least squares should bend";
  EXPECT_LT(worst_from_clean(central), 1e-3);
  EXPECT_LT(worst_from_clean(result->estimate), 1e-2);  // Full() stops at 1 mm steps
  const double gap = (GraphRobustCost(result->estimate, losses) - reference) / reference;
  EXPECT_LE(gap, 1e-4) << "distributed " << GraphRobustCost(result->estimate, losses) << " centralised " << reference;
  EXPECT_GE(gap, -1e-4);
}

// Absolute constraints (a GNSS fix, the ENU base node) on a robot that does
// not hold the gauge: the team is anchored by them alone, as SolvePoseGraph
// anchors the merged graph, so the lowest robot must not fix a vertex too.
// The two fixes sit 1.5 m and 0.2 rad off the file's frame, which a second
// anchor would fight.
TEST(Team, AbsoluteConstraintsOnANonHolderAnchorTheWholeTeamOnce) {
  auto team = Blocks(4);
  const Pose3 offset(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ())), Eigen::Vector3d(1.5, -1.0, 0.3));
  RobotSubgraph& anchored = team[2];
  const auto& poses = anchored.inner.poses();
  for (auto it : {poses.begin(), std::prev(poses.end())}) {
    PoseConstraint fix;
    fix.from = kEnuBaseKey;
    fix.to = it->first;
    fix.kind = ConstraintKind::kAbsolute;
    fix.T_from_to = offset * it->second;
    fix.information = 10.0 * Matrix6d::Identity();
    ASSERT_TRUE(anchored.inner.AddConstraint(fix).ok());
  }
  const double central = CentralChi2(team);
  auto result = RunTeam(team, Full());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_TRUE(result->converged);
  const double gap = (GraphChi2(result->estimate) - central) / central;
  EXPECT_LE(gap, 1e-4) << "final " << GraphChi2(result->estimate) << " centralised " << central;
  EXPECT_GE(gap, -1e-9) << "below the centralised optimum: the costs disagree";
}

// A false separator between robots 0 and 1 bends round 1; once both agents
// take it out (an outlier filter's verdict), round 2 ends on the clean
// team's centralised optimum, as if it had never been there.
TEST(Team, RemovingAFalseSeparatorFromBothEndsReachesTheCleanOptimum) {
  std::vector<RobotSubgraph> team = Blocks(4);
  const double central = CentralChi2(team);
  auto shared = std::find_if(team[0].separators.begin(), team[0].separators.end(),
                             [](const PoseConstraint& c) { return KeyRobot(c.to) == 1 || KeyRobot(c.from) == 1; });
  ASSERT_NE(shared, team[0].separators.end());
  PoseConstraint wrong = *shared;
  wrong.T_from_to = wrong.T_from_to * Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitZ())),
                                            Eigen::Vector3d(3.0, -2.0, 0.5));
  wrong.information = 100.0 * Matrix6d::Identity();
  InProcessBus bus({0, 1, 2, 3});
  std::vector<std::unique_ptr<Agent>> agents;
  for (const auto& sub : team) {
    auto agent = Agent::Create(sub, Full().agent, bus.Endpoint(sub.robot));
    ASSERT_TRUE(agent.ok()) << agent.status().ToString();
    agents.push_back(std::move(*agent));
  }
  // On a vertex pair of its own, so taking it out cannot take the true one.
  wrong.to = team[0].inner.HasPose(wrong.from) ? wrong.to + 1 : wrong.to;
  wrong.from = team[0].inner.HasPose(wrong.from) ? wrong.from : wrong.from + 1;
  ASSERT_TRUE(agents[0]->AddSeparator(wrong).ok());
  ASSERT_TRUE(agents[1]->AddSeparator(wrong).ok());
  double t = 0.0;
  RunUntilDone(bus, agents, &t);
  auto gap_of = [&] {
    std::vector<RobotSubgraph> final_team;
    for (const auto& a : agents) {
      RobotSubgraph sub = a->problem();
      for (const auto& [key, pose] : a->estimate()) EXPECT_TRUE(sub.inner.SetPose(key, pose).ok());
      std::erase_if(sub.separators, [&](const PoseConstraint& c) { return c.from == wrong.from && c.to == wrong.to; });
      final_team.push_back(std::move(sub));
    }
    return (GraphChi2(*MergeTeam(final_team)) - central) / central;
  };
  EXPECT_GT(gap_of(), 1e-2) << "the false separator should have bent round 1";
  EXPECT_EQ(agents[1]->RemoveSeparator(wrong.to, wrong.from).code(), StatusCode::kNotFound) << "directed";
  EXPECT_TRUE(agents[0]->RemoveSeparator(wrong.from, wrong.to).ok());
  EXPECT_TRUE(agents[1]->RemoveSeparator(wrong.from, wrong.to).ok());
  EXPECT_EQ(agents[0]->RemoveSeparator(wrong.from, wrong.to).code(), StatusCode::kNotFound) << "once";
  RunUntilDone(bus, agents, &t);
  for (const auto& a : agents) EXPECT_EQ(a->summary().termination, Termination::kConverged);
  const double gap = gap_of();
  EXPECT_LE(gap, 1e-4);
  EXPECT_GE(gap, -1e-9);
}

// ARGoS's clean four-robot folder lists five separators in robot 1's file
// only, and its two copies of others differ in the sixth decimal. Read as a
// folder, both robots hold every separator (ReconcileSeparators), and the
// team reaches the centralised optimum; before, an agent refused every
// message naming a vertex it shared no separator with, robot 3 never
// finished a sweep, and the run went on for simulated hours with no word.
TEST(Team, AFolderWhoseFilesDisagreeOnSeparatorsStillConverges) {
  auto team = ReadMultiRobotFolder(
      testing::SharedData("multirobot_outliers_pcm/argos_simulation/clean/example_4robots").string());
  ASSERT_TRUE(team.ok()) << team.status().ToString();
  EXPECT_GE(team->warnings.size(), 5u);
  auto result = RunTeam(team->robots, Full());
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_TRUE(result->converged);
  PoseGraph central = *MergeSubgraphs(team->robots);
  const SolverSummary solved = SolvePoseGraph(SolverOptions::Centralised(), &central);
  ASSERT_TRUE(solved.ok()) << solved.message;
  EXPECT_LE((GraphChi2(result->estimate) - solved.final_chi2) / solved.final_chi2, 1e-4);
}

// Without the reconciliation (one robot holds a separator the other lacks)
// the agents still finish: estimates of vertices no own separator touches
// are skipped and counted, not a reason to drop the message.
TEST(Team, AnAgentSkipsEstimatesOfVerticesNoSeparatorOfItsTouches) {
  auto team = Blocks(4);
  const auto it = std::find_if(team[0].separators.begin(), team[0].separators.end(),
                               [](const PoseConstraint& c) { return KeyRobot(c.from) == 1 || KeyRobot(c.to) == 1; });
  ASSERT_NE(it, team[0].separators.end());
  team[0].separators.erase(it);  // robot 1 still holds it
  TeamOptions options = Full();
  options.max_time_s = 600;
  auto result = RunTeam(team, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_LT(result->simulated_s, options.max_time_s) << "the team stalled";
  EXPECT_GT(result->agents[0].values_ignored, 0u);
}

}  // namespace
}  // namespace cmap::consensus

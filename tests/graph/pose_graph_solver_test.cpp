#include "graph/pose_graph_solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "geometry/so3.h"
#include "graph/chi2.h"
#include "io/g2o_io.h"
#include "test_paths.h"

namespace cmap {
namespace {

using cmap::testing::SharedData;

struct Benchmark {
  const char* file;
  double best_chi2;  // g2o's LM with CHOLMOD, best of several initialisations
};

class BenchmarkChi2 : public ::testing::TestWithParam<Benchmark> {};

// The centralised options stop early (function tolerance 1e-6); this is the
// bound that may cost: 1e-4 relative of the g2o optimum.
TEST_P(BenchmarkChi2, ChordalInitialisationEndsWithinOneInTenThousandOfBestKnown) {
  auto read = ReadG2o(SharedData(std::string("pgo3d_benchmarks/") + GetParam().file).string());
  ASSERT_TRUE(read.ok()) << read.status().ToString();
  SolverOptions options = SolverOptions::Centralised();
  options.num_threads = 2;
  const SolverSummary s = SolvePoseGraph(options, &read->graph);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_LE(s.final_chi2, GetParam().best_chi2 * (1 + 1e-4)) << GetParam().file;
  EXPECT_GE(s.final_chi2, GetParam().best_chi2 * (1 - 1e-4)) << "below the optimum: cost is wrong";
  EXPECT_NEAR(GraphChi2(read->graph), s.final_chi2, 1e-9 * s.final_chi2);
}

INSTANTIATE_TEST_SUITE_P(Pgo3d, BenchmarkChi2,
                         ::testing::Values(Benchmark{"smallGrid3D.g2o", 458.1538},
                                           Benchmark{"sphere2500.g2o", 727.1495},
                                           Benchmark{"parking-garage.g2o", 1.238684},
                                           Benchmark{"torus3D.g2o", 14574.75}),
                         [](const ::testing::TestParamInfo<Benchmark>& info) {
                           std::string name = info.param.file;
                           name = name.substr(0, name.find('.'));
                           std::erase(name, '-');
                           return name;
                         });

// A noise-free ring: the solver must recover ground truth from a perturbed guess.
PoseGraph NoiseFreeRing(std::vector<Pose3>* truth) {
  PoseGraph g;
  const int n = 20;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    truth->push_back(Pose3(Eigen::Matrix3d(ExpSO3({0.1 * std::sin(a), 0, a})),
                           Eigen::Vector3d(5 * std::cos(a), 5 * std::sin(a), 0.3 * std::sin(2 * a))));
  }
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.2);
  for (int i = 0; i < n; ++i) {
    Pose3 guess = (*truth)[i];
    guess.translation += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    EXPECT_TRUE(g.AddPose(i, i == 0 ? (*truth)[0] : guess).ok());
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    // Stiff odometry: a unit-information ring folds for the price of one outlier.
    PoseConstraint c{Key(i), Key(j), (*truth)[i].Inverse() * (*truth)[j], Matrix6d::Identity() * 100,
                     ClassifyConstraint(i, j)};
    EXPECT_TRUE(g.AddConstraint(c).ok());
  }
  return g;
}

TEST(PoseGraphSolver, RecoversNoiseFreeRingFromEveryInitialisation) {
  for (InitialGuess init : {InitialGuess::kFile, InitialGuess::kOdometry, InitialGuess::kChordal}) {
    std::vector<Pose3> truth;
    PoseGraph g = NoiseFreeRing(&truth);
    SolverOptions options;
    options.initial_guess = init;
    const SolverSummary s = SolvePoseGraph(options, &g);
    ASSERT_TRUE(s.ok()) << s.message;
    EXPECT_LT(s.final_chi2, 1e-12);
    EXPECT_EQ(s.anchored_components, 1);  // vertex 0 holds the gauge
    for (size_t i = 0; i < truth.size(); ++i) {
      EXPECT_LT(TranslationDistance(g.pose(i), truth[i]), 1e-6) << i;
    }
  }
}

// Worst translation error after solving the ring plus one gross outlier.
double WorstErrorWithOutlier(const RobustLoss& loop_closure_loss, int* anchored) {
  std::vector<Pose3> truth;
  PoseGraph g = NoiseFreeRing(&truth);
  EXPECT_TRUE(g.AddConstraint({kEnuBaseKey, 0, truth[0], Matrix6d::Identity() * 100,
                               ConstraintKind::kAbsolute})
                  .ok());
  PoseConstraint outlier{3, 12, Pose3(), Matrix6d::Identity(), ConstraintKind::kLoopClosure};
  outlier.T_from_to.translation = {30, 0, 0};
  EXPECT_TRUE(g.AddConstraint(outlier).ok());
  SolverOptions options;
  // The chordal relaxation is least squares and would absorb the outlier;
  // odometry chaining does not look at loop closures.
  options.initial_guess = InitialGuess::kOdometry;
  options.loop_closure_loss = loop_closure_loss;
  const SolverSummary s = SolvePoseGraph(options, &g);
  EXPECT_TRUE(s.ok()) << s.message;
  *anchored = s.anchored_components;
  double worst = 0;
  for (size_t i = 0; i < truth.size(); ++i) worst = std::max(worst, TranslationDistance(g.pose(i), truth[i]));
  return worst;
}

TEST(PoseGraphSolver, AbsoluteConstraintsHoldTheGaugeAndRobustLossesSuppressAnOutlier) {
  int anchored = -1;
  EXPECT_GT(WorstErrorWithOutlier(RobustLoss{}, &anchored), 1.0);
  EXPECT_EQ(anchored, 0);  // the absolute constraint holds the gauge
  EXPECT_LT(WorstErrorWithOutlier(*RobustLoss::Parse("cauchy:1"), &anchored), 0.1);
}

// A 20-pose straight drive whose odometry says every step pitches up by
// 0.01 rad (a wheel slipping on a slope that is not there): on odometry
// alone the last pose is pitched 0.19 rad. Level priors at every pose (the
// IMU's truth, sigma 0.002 rad) hold each pose within a few sigma of level,
// and the solution's chi2 is GraphChi2's, priors included.
TEST(PoseGraphSolver, AttitudePriorsKeepADriftingChainLevel) {
  PoseGraph graph;
  const Pose3 step(Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY())),
                   Eigen::Vector3d(1, 0, 0));
  Pose3 T;
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE(graph.AddPose(MakeKey(0, i), T).ok());
    if (i > 0) {
      PoseConstraint c;
      c.from = MakeKey(0, i - 1);
      c.to = MakeKey(0, i);
      c.T_from_to = step;
      c.information = Matrix6d::Identity() * 1e4;
      ASSERT_TRUE(graph.AddConstraint(c).ok());
    }
    T = T * step;
  }
  ASSERT_TRUE(graph.SetFixed(MakeKey(0, 0)).ok());
  PoseGraph levelled = graph;
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE(levelled.AddAttitudePrior({MakeKey(0, i), Eigen::Vector3d::UnitZ(), 1.0 / (0.002 * 0.002)}).ok());
  }
  SolverOptions options;
  options.initial_guess = InitialGuess::kFile;
  ASSERT_TRUE(SolvePoseGraph(options, &graph).ok());
  const SolverSummary s = SolvePoseGraph(options, &levelled);
  ASSERT_TRUE(s.ok()) << s.message;
  const auto tilt = [](const Pose3& P) {
    return std::acos(std::clamp(P.R().col(2).z(), -1.0, 1.0));
  };
  EXPECT_NEAR(tilt(graph.pose(MakeKey(0, 19))), 0.19, 1e-3) << "odometry alone keeps the drift";
  for (int i = 0; i < 20; ++i) EXPECT_LT(tilt(levelled.pose(MakeKey(0, i))), 0.01) << "pose " << i;
  EXPECT_NEAR(GraphChi2(levelled), s.final_chi2, 1e-6 * s.final_chi2);
}

// With attitude priors, tilt is measured, not a gauge freedom: the vertex
// that anchors the gauge keeps its position and heading but levels like the
// others, so the optimum is the same wherever that vertex started.
TEST(PoseGraphSolver, WithAttitudePriorsTheGaugeAnchorsTiltIsFree) {
  const auto chain = [](double first_tilt_rad) {
    PoseGraph graph;
    for (int i = 0; i < 5; ++i) {
      const double tilt = i == 0 ? first_tilt_rad : 0.0;
      EXPECT_TRUE(graph.AddPose(MakeKey(0, i), Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX())),
                                                     Eigen::Vector3d(i, 0, 0))).ok());
      EXPECT_TRUE(graph.AddAttitudePrior({MakeKey(0, i), Eigen::Vector3d::UnitZ(), 1e4}).ok());
      if (i == 0) continue;
      PoseConstraint c;
      c.from = MakeKey(0, i - 1);
      c.to = MakeKey(0, i);
      c.T_from_to = Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0));
      c.information = Matrix6d::Identity() * 100.0;
      EXPECT_TRUE(graph.AddConstraint(c).ok());
    }
    SolverOptions options;
    options.initial_guess = InitialGuess::kFile;
    const SolverSummary s = SolvePoseGraph(options, &graph);
    EXPECT_TRUE(s.ok()) << s.message;
    EXPECT_TRUE(graph.IsGaugeAnchor(MakeKey(0, 0)));
    return std::make_pair(s.final_chi2, graph.pose(MakeKey(0, 0)));
  };
  const auto [level_chi2, level_anchor] = chain(0.0);
  const auto [tilted_chi2, tilted_anchor] = chain(0.05);
  EXPECT_NEAR(level_chi2, 0.0, 1e-12);
  EXPECT_NEAR(tilted_chi2, 0.0, 1e-8) << "the tilted anchor levelled";
  EXPECT_LT(RotationAngle(tilted_anchor, level_anchor), 1e-5);
  EXPECT_LT(TranslationDistance(tilted_anchor, level_anchor), 1e-12) << "its position stays";
}

TEST(PoseGraphSolver, InvalidOptionsFailWithoutTouchingTheGraph) {
  std::vector<Pose3> truth;
  PoseGraph g = NoiseFreeRing(&truth);
  const Pose3 before = g.pose(5);
  SolverOptions options;
  options.num_threads = 0;
  const SolverSummary s = SolvePoseGraph(options, &g);
  EXPECT_EQ(s.termination, SolverTermination::kFailure);
  EXPECT_NE(s.message.find("num_threads"), std::string::npos);
  EXPECT_LT(TranslationDistance(g.pose(5), before), 1e-15);
}

// Truncated least squares gives the outlier no pull at all once GNC has
// graduated, so the noise-free ring comes back exactly; Cauchy still
// leaves it a little.
TEST(PoseGraphSolver, GncTlsGivesAnOutlierNoPull) {
  int anchored = -1;
  EXPECT_LT(WorstErrorWithOutlier(*RobustLoss::Parse("gnc-tls:3"), &anchored), 1e-6);
  EXPECT_GT(WorstErrorWithOutlier(*RobustLoss::Parse("cauchy:1"), &anchored), 1e-4);
}

// rho'(s) against central differences of rho(s), away from the kinks, for
// every kernel and GNC surrogates from nearly convex to TLS itself.
TEST(RobustLoss, WeightIsTheDerivativeOfTheCost) {
  std::vector<RobustLoss> losses = {{}, *RobustLoss::Parse("huber:2"), *RobustLoss::Parse("cauchy:2")};
  for (double mu : {0.01, 1.0, 100.0, std::numeric_limits<double>::infinity()}) {
    RobustLoss tls = *RobustLoss::Parse("gnc-tls:2");
    tls.mu = mu;
    losses.push_back(tls);
  }
  for (const RobustLoss& loss : losses) {
    for (double s = 0.013; s < 600.0; s *= 1.37) {
      const double h = 1e-6 * s;
      const double numeric = (RobustCost(loss, s + h) - RobustCost(loss, s - h)) / (2 * h);
      EXPECT_NEAR(RobustWeight(loss, s), numeric, 1e-5) << loss.ToString() << " mu " << loss.mu << " s " << s;
    }
  }
  EXPECT_NEAR(RobustWeight(losses[1], 16.0), 0.5, 1e-15);  // rho = 2 b sqrt(s) - b^2
  EXPECT_NEAR(RobustWeight(losses[2], 4.0), 0.5, 1e-15);   // rho = c^2 log(1 + s / c^2)
}

// The surrogate is continuous at both ends of its transition band, weighs
// 1 below it and 0 above, and at mu = inf is min(s, c^2).
TEST(RobustLoss, GncTlsSurrogateJoinsLeastSquaresToTheTruncation) {
  RobustLoss loss = *RobustLoss::Parse("gnc-tls:3");
  const double c2 = 9.0;
  for (double mu : {0.01, 0.3, 5.0, 100.0}) {
    loss.mu = mu;
    for (double edge : {mu / (mu + 1) * c2, (mu + 1) / mu * c2}) {
      EXPECT_NEAR(RobustCost(loss, edge * (1 - 1e-9)), RobustCost(loss, edge * (1 + 1e-9)), 1e-6 * c2) << mu;
    }
    EXPECT_EQ(RobustWeight(loss, 0.99 * mu / (mu + 1) * c2), 1.0);
    EXPECT_EQ(RobustWeight(loss, 1.01 * (mu + 1) / mu * c2), 0.0);
    EXPECT_EQ(RobustCost(loss, 1e6), c2);
  }
  loss.mu = std::numeric_limits<double>::infinity();
  EXPECT_EQ(RobustCost(loss, 8.0), 8.0);
  EXPECT_EQ(RobustCost(loss, 10.0), 9.0);
}

TEST(GncSchedule, WalksFromItsFirstMuToItsLastThenTls) {
  const GncSchedule schedule;  // 0.01 * 1.4^k <= 100: k = 0..27
  EXPECT_EQ(schedule.Levels(), 28);
  EXPECT_DOUBLE_EQ(schedule.Mu(0), 0.01);
  EXPECT_NEAR(schedule.Mu(27), 0.01 * std::pow(1.4, 27), 1e-9);
  EXPECT_TRUE(std::isinf(schedule.Mu(28)));
  GncSchedule bad;
  bad.mu_factor = 1.0;
  std::string why;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("mu_factor"), std::string::npos) << why;
}

TEST(RobustLoss, ParsesAndRejects) {
  EXPECT_EQ(RobustLoss::Parse("huber:1.5")->scale, 1.5);
  EXPECT_EQ(RobustLoss::Parse("cauchy")->type, RobustLoss::Type::kCauchy);
  EXPECT_EQ(RobustLoss::Parse("none")->type, RobustLoss::Type::kNone);
  EXPECT_EQ(RobustLoss::Parse("gnc-tls:4.1")->type, RobustLoss::Type::kGncTls);
  EXPECT_EQ(RobustLoss::Parse("gnc-tls:4.1")->ToString(), "gnc-tls:4.1");
  EXPECT_FALSE(RobustLoss::Parse("gnc-tls:0").ok());
  EXPECT_FALSE(RobustLoss::Parse("tukey:1").ok());
  EXPECT_FALSE(RobustLoss::Parse("huber:-1").ok());
  EXPECT_FALSE(RobustLoss::Parse("huber:1x").ok());
}

}  // namespace
}  // namespace cmap

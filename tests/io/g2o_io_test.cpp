#include "io/g2o_io.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "test_paths.h"

namespace cmap {
namespace {

using cmap::testing::SharedData;

const char* kIdentityInfo = "1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1";

std::string Edge(int i, int j, double x, const char* info = kIdentityInfo) {
  return "EDGE_SE3:QUAT " + std::to_string(i) + " " + std::to_string(j) + " " + std::to_string(x) +
         " 0 0 0 0 0 1 " + info + "\n";
}

TEST(G2oIo, ParsesVerticesEdgesAndFix) {
  const std::string text =
      "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nVERTEX_SE3:QUAT 1 1 0 0 0 0 0 1\n# comment\n\n" +
      Edge(0, 1, 1.0) + "FIX 0\n";
  auto r = ParseG2o(text, "t.g2o");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->graph.num_poses(), 2);
  EXPECT_EQ(r->graph.num_constraints(), 1);
  EXPECT_TRUE(r->graph.IsFixed(0));
  EXPECT_EQ(r->graph.constraints()[0].kind, ConstraintKind::kOdometry);
}

TEST(G2oIo, InitialisesFilesWithoutVerticesByChainingOdometry) {
  auto r = ParseG2o(Edge(0, 1, 1.0) + Edge(1, 2, 2.0) + Edge(0, 2, 5.0), "novertex.g2o");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_EQ(r->initialised_vertices, 3);
  // Chained along odometry 0->1->2 (x = 3), not through the loop closure (x = 5).
  EXPECT_NEAR(r->graph.pose(2).translation.x(), 3.0, 1e-12);
}

TEST(G2oIo, TruncatedUpstreamLineIsReportedWithFileAndLine) {
  const auto path = SharedData(
      "multirobot_outliers_pcm/pairwise_consistency_maximization/spoiled/simulation/"
      "example_2robots/1.g2o");
  ASSERT_TRUE(std::filesystem::exists(path)) << path;
  auto r = ReadG2o(path.string());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("1.g2o:16:"), std::string::npos) << r.status().message();
  // The folder reader refuses the whole team rather than using half of it.
  EXPECT_FALSE(ReadMultiRobotFolder(path.parent_path().string()).ok());
  // Unless asked to skip lines with no supported tag, and count them.
  G2oReadOptions skip;
  skip.skip_unknown_lines = true;
  auto team = ReadMultiRobotFolder(path.parent_path().string(), skip);
  ASSERT_TRUE(team.ok()) << team.status().ToString();
  EXPECT_EQ(team->skipped_lines, 1);
  EXPECT_EQ(team->robots[1].inner.num_poses(), 21);
  // A malformed line with a supported tag is still refused.
  EXPECT_FALSE(ParseG2o("VERTEX_SE3:QUAT 0 0 0 0 0 0 0\n", "t.g2o", skip).ok());
}

TEST(G2oIo, MalformedLinesNameTheirLine) {
  struct Case {
    std::string text;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {"VERTEX_SE3:QUAT 0 0 0 0 0 0 0\n", "t.g2o:1: VERTEX_SE3:QUAT expects 8 values"},
      {"VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nVERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\n", "t.g2o:2: duplicate"},
      {"VERTEX_SE3:QUAT 0 0 nan 0 0 0 0 1\n", "t.g2o:1: 'nan' is not a finite number"},
      {"VERTEX_SE3:QUAT 0 0 0 0 0 0 0 3\n", "t.g2o:1: quaternion norm 3"},
      {"VERTEX_SE2 0 0 0 0\n", "t.g2o:1: unsupported tag 'VERTEX_SE2'"},
      {"VERTEX_SE3:QUAT x 0 0 0 0 0 0 1\n", "t.g2o:1: bad vertex id"},
      {Edge(3, 3, 1.0), "t.g2o:1: edge joins a vertex to itself"},
      {"\n" + Edge(0, 1, 1.0) + "EDGE_SE3:QUAT 0 1 1 0 0 0 0 0 1 1 0\n", "t.g2o:3:"},
      {"VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nVERTEX_SE3:QUAT 5 0 0 0 0 0 0 1\n" + Edge(5, 6, 1.0) +
           Edge(8, 9, 1.0),
       "vertex 8 has no VERTEX line"},
  };
  for (const auto& c : cases) {
    auto r = ParseG2o(c.text, "t.g2o");
    ASSERT_FALSE(r.ok()) << c.text;
    EXPECT_NE(r.status().message().find(c.expect), std::string::npos)
        << "got: " << r.status().message() << "\nwant: " << c.expect;
  }
}

TEST(G2oIo, StrictRefusesIndefiniteInformationAndRepairCountsIt) {
  // z coupled with roll and pitch as in cubicle's third edge.
  const char* bad = "10 0 0 0 0 0 10 0 0 0 0 10 84022 132748 0 10 0 0 10 0 10";
  const std::string text = "VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\nVERTEX_SE3:QUAT 1 1 0 0 0 0 0 1\n" +
                           Edge(0, 1, 1.0, bad) + Edge(0, 1, 1.0);
  auto strict = ParseG2o(text, "t.g2o");
  ASSERT_FALSE(strict.ok());
  EXPECT_NE(strict.status().message().find("1 of 2 edges"), std::string::npos)
      << strict.status().message();
  EXPECT_NE(strict.status().message().find("line 3"), std::string::npos);
  G2oReadOptions repair;
  repair.information = InformationPolicy::kRepair;
  auto repaired = ParseG2o(text, "t.g2o", repair);
  ASSERT_TRUE(repaired.ok()) << repaired.status().ToString();
  EXPECT_EQ(repaired->repaired_information, 1);
  EXPECT_DOUBLE_EQ(repaired->graph.constraints()[0].information(2, 3), 0.0);
}

TEST(G2oIo, CubicleIsRefusedStrictlyAndRepairedOnRequest) {
  const auto path = SharedData("pgo3d_benchmarks/cubicle.g2o").string();
  auto strict = ReadG2o(path);
  ASSERT_FALSE(strict.ok());
  EXPECT_NE(strict.status().message().find("line 5753"), std::string::npos)
      << strict.status().message();
  G2oReadOptions repair;
  repair.information = InformationPolicy::kRepair;
  auto repaired = ReadG2o(path, repair);
  ASSERT_TRUE(repaired.ok());
  EXPECT_GT(repaired->repaired_information, 1000);
  EXPECT_EQ(repaired->graph.num_constraints(), 16869);
}

TEST(G2oIo, ReadsFilesWithoutFinalNewlineAndOffDiagonalInformation) {
  auto r = ReadG2o(SharedData("gtsam_small_g2o/pose3example-offdiagonal.txt").string());
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  EXPECT_GT(r->graph.num_constraints(), 0);
  EXPECT_DOUBLE_EQ(r->graph.constraints()[0].information(0, 1), 1.0);
}

TEST(G2oIo, WriteThenReadRoundTrips) {
  auto r = ReadG2o(SharedData("pgo3d_benchmarks/smallGrid3D.g2o").string());
  ASSERT_TRUE(r.ok());
  ASSERT_TRUE(r->graph.AddConstraint({kEnuBaseKey, 3, Pose3(), Matrix6d::Identity(),
                                      ConstraintKind::kAbsolute})
                  .ok());
  const auto path = (std::filesystem::temp_directory_path() / "cmap_roundtrip.g2o").string();
  ASSERT_TRUE(WriteG2o(path, r->graph).ok());
  auto back = ReadG2o(path);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  EXPECT_EQ(back->graph.num_poses(), r->graph.num_poses());
  ASSERT_EQ(back->graph.num_constraints(), r->graph.num_constraints());
  EXPECT_EQ(back->graph.constraints().back().from, kEnuBaseKey);
  for (const auto& [key, pose] : r->graph.poses()) {
    EXPECT_LT(TranslationDistance(pose, back->graph.pose(key)), 1e-12);
  }
  std::filesystem::remove(path);
}

TEST(G2oIo, MultiRobotFolderSplitsSeparatorsAndMergesThemOnce) {
  const auto dir = SharedData("multirobot_distributed_mapper/blocks_world/4robots").string();
  auto team = ReadMultiRobotFolder(dir);
  ASSERT_TRUE(team.ok()) << team.status().ToString();
  ASSERT_EQ(team->robots.size(), 4u);
  int separator_lines = 0;
  for (const auto& sub : team->robots) {
    separator_lines += static_cast<int>(sub.separators.size());
    for (const auto& [key, pose] : sub.inner.poses()) EXPECT_EQ(KeyRobot(key), sub.robot);
  }
  EXPECT_EQ(separator_lines, 64);  // README: 64 inter-robot lines
  auto merged = MergeSubgraphs(*team);
  ASSERT_TRUE(merged.ok());
  EXPECT_EQ(merged->num_poses(), 64);
  EXPECT_EQ(merged->num_constraints(), 176 - 32);  // = fullGraph.g2o's 144 edges
}

}  // namespace
}  // namespace cmap

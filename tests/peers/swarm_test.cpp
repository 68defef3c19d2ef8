// `cmap swarm`'s launcher end to end: three cmap-peer processes over DDS
// (loopback, own domain) on blocks world split into three robots converge
// to the centralised optimum, and every process exits 0 after SIGTERM.
#include "peers/swarm/launcher.h"

#include <gtest/gtest.h>

#include "peer_team.h"
#include "test_paths.h"

namespace cmap::peers {
namespace {

TEST(Swarm, ThreePeersConvergeToTheCentralisedOptimum) {
  SwarmScenario scenario;
  scenario.name = "blocks_split3";
  scenario.g2o_file =
      cmap::testing::SharedData("multirobot_distributed_mapper/blocks_world/4robots/fullGraph.g2o").string();
  scenario.split_robots = 3;
  scenario.peers = {"robot0", "robot1", "robot2"};
  scenario.peer_config_dir = (cmap::testing::SourceDir() / "configs/peers").string();
  scenario.timeout_s = 45;
  SwarmOptions options;
  options.peer_binary = (testing::BinaryDir() / "bin" / "cmap-peer").string();
  options.out_dir = (testing::BinaryDir() / "test_peers" / "swarm_three").string();
  options.domain_id = 160;
  auto result = RunSwarm(scenario, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  SCOPED_TRACE(SwarmResultToTable(*result));
  EXPECT_TRUE(result->converged) << result->message;
  EXPECT_LE(result->relative_gap, 1e-4) << "final " << result->final_chi2 << " centralised "
                                        << result->centralised_chi2;
  EXPECT_GE(result->relative_gap, -1e-9) << "below the optimum: the evaluation is wrong";
  ASSERT_EQ(result->robots.size(), 3u);
  for (const RobotReport& r : result->robots) {
    EXPECT_EQ(r.exit_status, 0) << r.name;
    EXPECT_EQ(r.termination, "CONVERGED") << r.name;
    EXPECT_GT(r.bytes_sent, 0u) << r.name;
    EXPECT_GT(r.topics.at("cmap/peer_status").samples_sent, 0u) << r.name;
    EXPECT_EQ(r.samples_rejected, 0u) << r.name;
    EXPECT_FALSE(r.ate_m.has_value());
  }
  const std::string json = SwarmResultToJson(*result);
  for (const char* key : {"\"converged\"", "\"seconds\"", "\"rounds\"", "\"final_chi2\"",
                          "\"centralised_chi2\"", "\"relative_gap\"", "\"ate_m\"", "\"bytes_sent\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
}

}  // namespace
}  // namespace cmap::peers

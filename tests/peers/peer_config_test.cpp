// PeerConfig and SwarmScenario files: every shipped file loads, the printed
// configuration reads back to the same values, and unknown keys or bad
// values are errors naming the key and the file.
#include "peers/peer/peer_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "io/trajectory_io.h"
#include "peers/swarm/scenario.h"
#include "test_paths.h"

namespace cmap::peers {
namespace {

using ::testing::HasSubstr;

std::string WriteTemp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("cmap_peer_config_" + name);
  EXPECT_TRUE(WriteFileAtomically(path.string(), text).ok());
  return path.string();
}

TEST(PeerConfig, EveryShippedPeerConfigLoads) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(cmap::testing::SourceDir() / "configs/peers")) {
    auto config = LoadPeerConfig(entry.path().string());
    EXPECT_TRUE(config.ok()) << config.status().ToString();
    ++count;
  }
  EXPECT_GE(count, 5);
}

TEST(PeerConfig, PrintedConfigReadsBackIdentically) {
  auto config = LoadPeerConfig((cmap::testing::SourceDir() / "configs/peers/robot3.yaml").string());
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  config->dds.domain_id = 17;
  config->consensus.gamma = 1.3;
  config->consensus.refine_relative_decrease = 1e-9;
  config->loop.idle_sleep_s = 0.001;
  EXPECT_FALSE(config->ros2.enabled);  // the shipped configs leave ROS 2 outputs off
  config->ros2.enabled = true;
  config->ros2.publish_period_s = 0.25;
  config->dds.keystore = "/srv/cmap/keys";
  const std::string yaml = PeerConfigToYaml(*config);
  auto again = LoadPeerConfig(WriteTemp("roundtrip.yaml", yaml));
  ASSERT_TRUE(again.ok()) << again.status().ToString() << "\n" << yaml;
  EXPECT_EQ(PeerConfigToYaml(*again), yaml);
  EXPECT_EQ(again->robot_id, 3);
  EXPECT_EQ(again->dds.domain_id, 17);
  EXPECT_EQ(again->consensus.gamma, 1.3);
  EXPECT_EQ(again->consensus.refine_relative_decrease, 1e-9);
  EXPECT_TRUE(again->ros2.enabled);
  EXPECT_EQ(again->ros2.publish_period_s, 0.25);
  EXPECT_EQ(again->dds.keystore, "/srv/cmap/keys");
  EXPECT_THAT(yaml, HasSubstr("security:\n  keystore: /srv/cmap/keys"));
}

TEST(PeerConfig, RejectsUnknownKeysAndBadValues) {
  const std::string unknown = WriteTemp("unknown.yaml", "robot: {id: 1}\ndds: {domian_id: 3}\n");
  auto s = LoadPeerConfig(unknown);
  EXPECT_THAT(s.status().message(), HasSubstr("unknown key 'domian_id' in dds"));
  EXPECT_THAT(s.status().message(), HasSubstr(unknown));
  EXPECT_THAT(LoadPeerConfig(WriteTemp("top.yaml", "robot: {id: 1}\nsensors: {}\n")).status().message(),
              HasSubstr("unknown key 'sensors'"));
  EXPECT_THAT(LoadPeerConfig(WriteTemp("domain.yaml", "robot: {id: 1}\ndds: {domain_id: 240}\n"))
                  .status().message(), HasSubstr("domain_id 240"));
  EXPECT_THAT(LoadPeerConfig(WriteTemp("mode.yaml", "robot: {id: 1}\nconsensus: {mode: fast}\n"))
                  .status().message(), HasSubstr("consensus.mode must be one of full, dgs"));
  EXPECT_THAT(LoadPeerConfig(WriteTemp("ros2.yaml", "robot: {id: 1}\nros2: {enabled: true, publish_period_s: 0}\n"))
                  .status().message(), HasSubstr("ros2.publish_period_s must be positive"));
  EXPECT_THAT(LoadPeerConfig(WriteTemp("norobot.yaml", "dds: {domain_id: 2}\n")).status().message(),
              HasSubstr("robot"));
}

TEST(PeerConfig, ReadsTheLiveSection) {
  const std::string data = (cmap::testing::SourceDir() / "configs").string();  // any folder: not read here
  auto config = LoadPeerConfig(WriteTemp("live.yaml",
      "robot: {id: 1, name: reu1}\ndata: {dataset: " + data + "}\n"
      "live: {enabled: true, max_clouds: 8, end_after_s: 3, wait_for_data_s: 20, extrinsic_from_tf: false, "
      "best_effort: true}\n"));
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  EXPECT_TRUE(config->live.enabled);
  EXPECT_EQ(config->live.max_clouds, 8);
  EXPECT_EQ(config->live.end_after_s, 3.0);
  EXPECT_FALSE(config->live.extrinsic_from_tf);
  EXPECT_TRUE(config->live.best_effort);
  auto again = LoadPeerConfig(WriteTemp("live_again.yaml", PeerConfigToYaml(*config)));
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(PeerConfigToYaml(*again), PeerConfigToYaml(*config));
  EXPECT_THAT(LoadPeerConfig(WriteTemp("live_bad.yaml", "robot: {id: 1}\nlive: {max_clouds: 0}\n"))
                  .status().message(), HasSubstr("max_clouds"));
}

TEST(PeerConfig, ReadsTheOutliersSection) {
  auto config = LoadPeerConfig(WriteTemp("outliers.yaml",
      "robot: {id: 1}\nconsensus: {loss: huber:2}\n"
      "outliers: {pcm: {enabled: true, probability: 0.99, data: true}, robust: {kernel: cauchy, scale: 0.5}}\n"));
  ASSERT_TRUE(config.ok()) << config.status().ToString();
  EXPECT_EQ(config->outliers.pcm_probability, 0.99);
  EXPECT_TRUE(config->outliers.pcm_data);
  const SolverOptions& local = config->consensus.local_solver;
  EXPECT_EQ(local.separator_loss.type, RobustLoss::Type::kCauchy);
  EXPECT_EQ(local.loop_closure_loss.scale, 0.5);
  EXPECT_EQ(local.odometry_loss.type, RobustLoss::Type::kHuber) << "consensus.loss for the other kinds";
  auto again = LoadPeerConfig(WriteTemp("outliers_again.yaml", PeerConfigToYaml(*config)));
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  EXPECT_EQ(PeerConfigToYaml(*again), PeerConfigToYaml(*config));
  auto tls = LoadPeerConfig(WriteTemp("tls.yaml", "robot: {id: 1}\noutliers: {robust: {kernel: gnc-tls, scale: 4.1}}\n"));
  ASSERT_TRUE(tls.ok()) << tls.status().ToString();
  EXPECT_EQ(tls->consensus.local_solver.separator_loss.type, RobustLoss::Type::kGncTls);
  auto tls_again = LoadPeerConfig(WriteTemp("tls_again.yaml", PeerConfigToYaml(*tls)));
  ASSERT_TRUE(tls_again.ok()) << tls_again.status().ToString();
  EXPECT_EQ(tls_again->consensus.local_solver.loop_closure_loss.ToString(), "gnc-tls:4.1") << PeerConfigToYaml(*tls);
  EXPECT_THAT(LoadPeerConfig(WriteTemp("p.yaml", "robot: {id: 1}\noutliers: {pcm: {probability: 1.5}}\n"))
                  .status().message(), HasSubstr("outliers.pcm.probability"));
  EXPECT_THAT(LoadPeerConfig(WriteTemp("k.yaml", "robot: {id: 1}\noutliers: {robust: {kernel: tukey}}\n"))
                  .status().message(), HasSubstr("kernel"));
  EXPECT_THAT(LoadPeerConfig(WriteTemp("u.yaml", "robot: {id: 1}\noutliers: {pcm: {enable: true}}\n"))
                  .status().message(), HasSubstr("unknown key 'enable'"));
}

TEST(SwarmScenario, ShippedScenariosLoad) {
  for (const char* name : {"blocks4.yaml", "sphere2500_5.yaml"}) {
    auto s = LoadSwarmScenario((cmap::testing::SourceDir() / "configs/scenarios" / name).string());
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    EXPECT_FALSE(s->peers.empty());
  }
}

// A simulation scenario's own sections are cmap sim's, false detections among them; false
// team matches are the swarm's to hand out (the peers add them).
TEST(SwarmScenario, LeavesTheSimulationSectionsToTheSimulator) {
  std::ifstream in(cmap::testing::SourceDir() / "configs/scenarios/lunar_team.yaml");
  const std::string base((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string spoiled = WriteTemp("spoiled.yaml", base + "\noutliers: {false_detections: 5}\n");
  auto s = LoadSwarmScenario(spoiled);
  ASSERT_TRUE(s.ok()) << s.status().ToString();
  EXPECT_TRUE(s->simulation);
  EXPECT_EQ(s->false_team_matches, 0);
  auto shipped = LoadSwarmScenario(
      (cmap::testing::SourceDir() / "configs/scenarios/lunar_team_false_matches.yaml").string());
  ASSERT_TRUE(shipped.ok()) << shipped.status().ToString();
  EXPECT_EQ(shipped->false_team_matches, 71);
  const std::string negative = WriteTemp("negative.yaml", base + "\noutliers: {false_team_matches: -3}\n");
  EXPECT_THAT(LoadSwarmScenario(negative).status().message(), HasSubstr("outliers.false_team_matches"));
  const std::string typo = WriteTemp("typo_outliers.yaml", base + "\noutliers: {false_team_match: 3}\n");
  EXPECT_THAT(LoadSwarmScenario(typo).status().message(), HasSubstr("false_team_match"));
}

TEST(SwarmScenario, ParsesFaultsAndRejectsBadOnes) {
  auto pause = ParseFault(Fault::Kind::kPause, "robot2@3.5:1.25");
  ASSERT_TRUE(pause.ok()) << pause.status().ToString();
  EXPECT_EQ(pause->peer, "robot2");
  EXPECT_EQ(pause->at_s, 3.5);
  EXPECT_EQ(pause->duration_s, 1.25);
  EXPECT_FALSE(ParseFault(Fault::Kind::kKill, "robot2").ok());
  EXPECT_FALSE(ParseFault(Fault::Kind::kPause, "robot2@3").ok());
  auto fresh = ParseFault(Fault::Kind::kRestartFresh, "robot1@4");
  ASSERT_TRUE(fresh.ok());
  EXPECT_STREQ(FaultKindName(fresh->kind), "restart-fresh");
  const std::string bad = WriteTemp("scenario.yaml",
      "name: x\ndata: {g2o_folder: d}\nteam: {peers: [a]}\n"
      "swarm: {faults: [{kind: kill, peer: b, at_s: 1}]}\n");
  EXPECT_THAT(LoadSwarmScenario(bad).status().message(), HasSubstr("not in team.peers"));
  const std::string typo = WriteTemp("typo.yaml", "name: x\ndata: {g2o_folder: d}\nteam: {peers: [a]}\ntimeout: 3\n");
  EXPECT_THAT(LoadSwarmScenario(typo).status().message(), HasSubstr("unknown key 'timeout'"));
}

TEST(SwarmScenario, ParsesNetworkFaults) {
  auto loss = ParseFault(Fault::Kind::kLoss, "30%@5:10");
  ASSERT_TRUE(loss.ok()) << loss.status().ToString();
  EXPECT_EQ(loss->percent, 30);
  EXPECT_EQ(loss->at_s, 5.0);
  EXPECT_EQ(loss->duration_s, 10.0);
  auto always = ParseFault(Fault::Kind::kLoss, "10");
  ASSERT_TRUE(always.ok());
  EXPECT_EQ(always->at_s, 0.0);
  EXPECT_EQ(always->duration_s, 0.0);
  EXPECT_FALSE(ParseFault(Fault::Kind::kLoss, "ten%").ok());
  EXPECT_FALSE(ParseFault(Fault::Kind::kLoss, "10%@5").ok());
  auto cut = ParseFault(Fault::Kind::kPartition, "a,b|c@2:20");
  ASSERT_TRUE(cut.ok()) << cut.status().ToString();
  EXPECT_EQ(cut->groups, (std::vector<std::vector<std::string>>{{"a", "b"}, {"c"}}));
  EXPECT_FALSE(ParseFault(Fault::Kind::kPartition, "a,b|c").ok()) << "a partition needs its window";
  const std::vector<std::string> team = {"a", "b", "c"};
  std::string why;
  EXPECT_TRUE(FaultIsValid(*cut, team, &why)) << why;
  EXPECT_FALSE(FaultIsValid(*ParseFault(Fault::Kind::kPartition, "a,b|b@1:1"), team, &why));
  EXPECT_THAT(why, HasSubstr("two groups"));
  EXPECT_FALSE(FaultIsValid(*ParseFault(Fault::Kind::kPartition, "a,b@1:1"), team, &why));
  EXPECT_FALSE(FaultIsValid(*ParseFault(Fault::Kind::kPartition, "a|d@1:1"), team, &why));
  EXPECT_THAT(why, HasSubstr("'d' is not in team.peers"));
  EXPECT_FALSE(FaultIsValid(*ParseFault(Fault::Kind::kLoss, "101%"), team, &why));
  const std::string yaml = WriteTemp("net.yaml",
      "name: x\ndata: {g2o_folder: d}\nteam: {peers: [a, b]}\n"
      "swarm: {faults: [{kind: loss, percent: 20, at_s: 1, duration_s: 2},\n"
      "                 {kind: partition, groups: [[a], [b]], at_s: 3, duration_s: 4}]}\n");
  auto scenario = LoadSwarmScenario(yaml);
  ASSERT_TRUE(scenario.ok()) << scenario.status().ToString();
  ASSERT_EQ(scenario->faults.size(), 2u);
  EXPECT_EQ(scenario->faults[0].percent, 20);
  EXPECT_EQ(scenario->faults[1].groups.size(), 2u);
}

TEST(PeerConfig, ChecksTheInterfaceAndInitialPeers) {
  DdsOptions dds;
  std::string why;
  dds.interface_address = "10.200.1.2";
  dds.initial_peers = {"10.200.1.3"};
  EXPECT_TRUE(dds.IsValid(&why)) << why;
  dds.loopback_only = true;
  EXPECT_FALSE(dds.IsValid(&why));
  dds.loopback_only = false;
  dds.interface_address = "eth0";
  EXPECT_FALSE(dds.IsValid(&why));
  EXPECT_THAT(why, HasSubstr("'eth0' is not an IPv4 address"));
  dds.interface_address = "";
  dds.initial_peers = {"10.200.1.300"};
  EXPECT_FALSE(dds.IsValid(&why));
}

}  // namespace
}  // namespace cmap::peers

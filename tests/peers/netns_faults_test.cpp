// The team on a real network: `cmap swarm --netns` puts each of blocks
// world's four peers in a network namespace of its own (peers/swarm/
// network_lab.h), so every sample crosses a veth interface and a bridge,
// and faults are nftables rules on those links. Label `faults`; needs root,
// iproute2 and nftables, and fails (never passes) when they are missing.
// Domains 176..180, one per test, which also tags its namespaces (the lab test: 183).
#include <gtest/gtest.h>

#include <chrono>
#include <future>
#include <nlohmann/json.hpp>
#include <thread>

#include "consensus/team.h"
#include "graph/chi2.h"
#include "graph/pose_graph_solver.h"
#include "io/g2o_io.h"
#include "io/trajectory_io.h"
#include "peer_team.h"
#include "peers/swarm/launcher.h"
#include "peers/swarm/network_lab.h"
#include "peers/swarm/team_data.h"
#include "test_paths.h"

namespace cmap::peers {
namespace {

const std::vector<std::string> kPeers = {"robot0", "robot1", "robot2", "robot3"};

SwarmScenario Blocks4() {
  SwarmScenario s;
  s.name = "blocks4_netns";
  s.g2o_folder = cmap::testing::SharedData("multirobot_distributed_mapper/blocks_world/4robots").string();
  s.peers = kPeers;
  s.peer_config_dir = (cmap::testing::SourceDir() / "configs/peers").string();
  s.timeout_s = 60;
  return s;
}

SwarmOptions InNamespaces(const std::string& name, int domain) {
  SwarmOptions o;
  o.peer_binary = (testing::BinaryDir() / "bin" / "cmap-peer").string();
  o.out_dir = (testing::BinaryDir() / "test_peers" / name).string();
  o.domain_id = domain;
  o.netns = true;
  o.verbose = false;
  return o;
}

Fault NetworkFault(Fault::Kind kind, const std::string& text) {
  auto f = ParseFault(kind, text);
  EXPECT_TRUE(f.ok()) << f.status().ToString();
  return f.ok() ? *f : Fault{};
}

class NetnsFaults : public ::testing::Test {
 protected:
  void SetUp() override {
    const Status supported = CheckNetworkLabSupport();
    ASSERT_TRUE(supported.ok()) << "network namespaces unavailable: " << supported.ToString();
  }
};

void ExpectOptimal(const StatusOr<SwarmResult>& result) {
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  SCOPED_TRACE(SwarmResultToTable(*result));
  EXPECT_TRUE(result->converged) << result->message;
  EXPECT_LE(result->relative_gap, 1e-4) << "final " << result->final_chi2 << " centralised "
                                        << result->centralised_chi2;
  EXPECT_GE(result->relative_gap, -1e-9) << "below the optimum: the evaluation is wrong";
  for (const RobotReport& r : result->robots) EXPECT_EQ(r.exit_status, 0) << r.name;
}

TEST_F(NetnsFaults, FourPeersInNamespacesReachTheOptimum) {
  ExpectOptimal(RunSwarm(Blocks4(), InNamespaces("netns_clean", 176)));
}

// The check that the links are real: with every packet dropped nobody
// discovers anybody (shared memory or loopback would have carried them).
TEST_F(NetnsFaults, NothingGetsThroughWhenEveryPacketIsDropped) {
  SwarmScenario scenario = Blocks4();
  scenario.timeout_s = 6;
  SwarmOptions options = InNamespaces("netns_blackout", 177);
  options.faults.push_back(NetworkFault(Fault::Kind::kLoss, "100%"));
  auto result = RunSwarm(scenario, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_FALSE(result->converged);
  for (const RobotReport& r : result->robots) {
    // A separator is used once the other robot's odometry chain lists its
    // vertex there: none arrives, so none is.
    EXPECT_EQ(r.separators, 0) << r.name << ": the peers found each other through the blackout";
    const auto chains = r.topics.find("cmap/odometry_chains");
    ASSERT_NE(chains, r.topics.end()) << r.name;
    EXPECT_EQ(chains->second.samples_received, 0u) << r.name;
  }
}

// Many radio meshes drop multicast: the peers find each other by unicast
// initial peers instead.
TEST_F(NetnsFaults, PeersFindEachOtherWithoutMulticast) {
  SwarmOptions options = InNamespaces("netns_unicast", 178);
  options.no_multicast = true;
  ExpectOptimal(RunSwarm(Blocks4(), options));
}

// A side of a partition, settled: each of its peers finished the same round
// seeing exactly its side.
bool SideSettled(const std::string& out, const std::vector<RobotId>& side) {
  std::optional<std::uint32_t> round;
  for (RobotId r : side) {
    auto text = ReadFileToString(fmt::format("{}/robot{}/status.json", out, r));
    if (!text.ok()) return false;
    const auto j = nlohmann::json::parse(*text, nullptr, false);
    if (j.is_discarded() || !j.value("done", false)) return false;
    if (j.value("live_robots", std::vector<RobotId>{}) != side) return false;
    const std::string t = j.value("termination", "");
    if (t != "CONVERGED" && t != "PEER_LOST") return false;
    if (round && *round != j.value("round", 0u)) return false;
    round = j.value("round", 0u);
  }
  return true;
}

// {0,1}|{2,3} for 12 s from 0.5 s, inside the first round (discovery takes
// about 0.1 s, the round 0.6 s): each side settles on its own graph while
// cut apart (with what it holds of the other side, however far that side
// got), and after the heal all four converge to the team's optimum.
TEST_F(NetnsFaults, EachSideOfAPartitionConvergesAndTheTeamAfterTheHeal) {
  const SwarmScenario scenario = Blocks4();
  SwarmOptions options = InNamespaces("netns_partition", 179);
  options.faults.push_back(NetworkFault(Fault::Kind::kPartition, "robot0,robot1|robot2,robot3@0.5:12"));
  auto data = PrepareTeamData(scenario, "", options.out_dir);
  ASSERT_TRUE(data.ok()) << data.status().ToString();
  const auto start = std::chrono::steady_clock::now();
  auto run = std::async(std::launch::async, [&] { return RunSwarm(scenario, options); });
  const std::vector<std::vector<RobotId>> sides = {{0, 1}, {2, 3}};
  std::vector<bool> settled(2, false);
  std::vector<double> gaps(2, 1.0);
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(12)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (std::chrono::steady_clock::now() - start < std::chrono::seconds(3)) continue;  // cut, noticed
    for (int s = 0; s < 2; ++s) {
      if (settled[s] || !SideSettled(options.out_dir, sides[s])) continue;
      settled[s] = true;
      const auto& o = sides[1 - s];
      // The side's estimates on the graph it can still use: the other
      // side's separators dropped, or their far vertices where it holds them.
      gaps[s] = testing::SurvivorsGap(*data, std::set<RobotId>(o.begin(), o.end()),
                                      [&](RobotId r) { return fmt::format("{}/robot{}", options.out_dir, r); });
    }
  }
  for (int s = 0; s < 2; ++s) {
    EXPECT_TRUE(settled[s]) << "side " << s << " never settled during the partition";
    EXPECT_LE(gaps[s], 1e-4) << "side " << s;
    EXPECT_GE(gaps[s], -1e-9) << "side " << s << ": below its optimum, the reference is wrong";
  }
  ExpectOptimal(run.get());
}

// 10 % of the packets lost on every link: the same result as a clean
// network (the 30 % figure is a benchmark: it takes a minute today).
TEST_F(NetnsFaults, TenPercentLossGivesTheCleanResult) {
  auto clean = RunSwarm(Blocks4(), InNamespaces("netns_loss_clean", 180));
  ExpectOptimal(clean);
  SwarmOptions options = InNamespaces("netns_loss10", 180);
  options.faults.push_back(NetworkFault(Fault::Kind::kLoss, "10%"));
  auto lossy = RunSwarm(Blocks4(), options);
  ExpectOptimal(lossy);
  ASSERT_TRUE(clean.ok() && lossy.ok());
  EXPECT_NEAR(lossy->final_chi2, clean->final_chi2, 1e-6 * clean->final_chi2);
}

TEST(NetworkLab, RefusesNamesItDidNotMake) {
  const Status supported = CheckNetworkLabSupport();
  ASSERT_TRUE(supported.ok()) << supported.ToString();
  auto first = NetworkLab::Create(183, 2);
  ASSERT_TRUE(first.ok()) << first.status().ToString();
  auto second = NetworkLab::Create(183, 2);
  ASSERT_FALSE(second.ok());
  EXPECT_NE(second.status().message().find("ip netns del cmap183p0"), std::string::npos)
      << second.status().message();
  EXPECT_FALSE(NetworkLab::Create(183, 0).ok());
  EXPECT_FALSE((*first)->SetLoss(101).ok());
  EXPECT_FALSE((*first)->SetPartition({{0}, {0, 1}}).ok()) << "peer 0 in two groups";
  EXPECT_FALSE((*first)->SetPartition({{0}, {2}}).ok()) << "no peer 2";
  first->reset();
  EXPECT_FALSE(std::filesystem::exists("/run/netns/cmap183p0")) << "the lab left its namespace";
  EXPECT_FALSE(std::filesystem::exists("/sys/class/net/cmbr183")) << "the lab left its bridge";
}

}  // namespace
}  // namespace cmap::peers

// `cmap keys`: the DDS Security keystore of a team (src/security/keystore.h),
// for peers run with `security: {keystore: DIR}` or --keystore DIR.
//   cmap keys --out DIR --team configs/scenarios/lunar_team.yaml
//   cmap keys --out DIR --robots 0,1,2
//   cmap keys --out DIR --revoke 2      (adds robot 2 to the CRL)
// Exit 0 on success, 1 when the keystore cannot be made, 2 for a usage error.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <iostream>

#include "cmap/commands.h"
#include "peers/dds/dds_transport.h"
#include "peers/peer/peer_config.h"
#include "peers/swarm/scenario.h"
#include "security/keystore.h"

namespace cmap::cli {
namespace {

struct KeysArgs {
  std::string out;
  std::string team;
  std::vector<int> robots;
  int revoke = -1;
  security::KeystoreOptions options;
};

// The robot ids of a scenario's peers, from their configs.
StatusOr<std::vector<RobotId>> TeamRobots(const std::string& scenario_path) {
  auto scenario = peers::LoadSwarmScenario(scenario_path);
  if (!scenario.ok()) return scenario.status();
  std::vector<RobotId> robots;
  for (const std::string& name : scenario->peers) {
    auto config = peers::LoadPeerConfig(fmt::format("{}/{}.yaml", scenario->peer_config_dir, name));
    if (!config.ok()) return config.status();
    robots.push_back(config->robot_id);
  }
  return robots;
}

int RunKeys(KeysArgs args) {
  if (args.revoke >= 0) {
    const Status revoked = security::RevokeEnclave(args.out, args.revoke);
    if (!revoked.ok()) {
      std::cerr << "cmap keys: " << revoked.message() << "\n";
      return 1;
    }
    std::cout << fmt::format("revoked robot {}: ship {} to every robot\n", args.revoke,
                             security::EnclaveFilesOf(args.out, args.revoke).crl.string());
    return 0;
  }
  if (args.team.empty() == args.robots.empty()) {
    std::cerr << "cmap keys: give the team as --team SCENARIO or --robots ID,ID,... (one of them)\n";
    return 2;
  }
  if (!args.team.empty()) {
    auto robots = TeamRobots(args.team);
    if (!robots.ok()) {
      std::cerr << "cmap keys: " << robots.status().message() << "\n";
      return 1;
    }
    args.options.robots = *robots;
  } else {
    args.options.robots.assign(args.robots.begin(), args.robots.end());
  }
  args.options.topics = peers::DdsTransport::TopicNames();
  const Status made = security::CreateKeystore(args.out, args.options);
  if (!made.ok()) {
    std::cerr << "cmap keys: " << made.message() << "\n";
    return made.code() == StatusCode::kInvalidArgument ? 2 : 1;
  }
  std::cout << fmt::format("keystore {} for robots {}: give each robot public/, enclaves/governance.p7s and "
                           "its enclaves/robot_<n>/; keep private/ off the robots\n",
                           args.out, fmt::join(args.options.robots, ", "));
  return 0;
}

}  // namespace

void RegisterKeysCommand(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<KeysArgs>();
  CLI::App* cmd = app.add_subcommand("keys", "make a team's DDS Security keystore (sros2 layout), or revoke a robot");
  cmd->add_option("--out", args->out, "the keystore folder (made; never overwritten)")->required();
  cmd->add_option("--team", args->team, "a swarm scenario (configs/scenarios/...): its peers' robots");
  cmd->add_option("--robots", args->robots, "robot ids, instead of --team")->delimiter(',');
  cmd->add_option("--revoke", args->revoke, "add this robot's certificate to the keystore's CRL");
  cmd->add_option("--valid-days", args->options.valid_days, "validity of certificates and permissions")
      ->capture_default_str();
  cmd->add_option("--organisation", args->options.organisation, "O= of every certificate")->capture_default_str();
  cmd->add_option("--domain-min", args->options.domain_id_min, "lowest DDS domain granted")->capture_default_str();
  cmd->add_option("--domain-max", args->options.domain_id_max, "highest DDS domain granted")->capture_default_str();
  cmd->callback([args, &exit_code] { exit_code = RunKeys(*args); });
}

}  // namespace cmap::cli

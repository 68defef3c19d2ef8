// `cmap bench security`: what DDS Security costs. Each back-end scenario
// (blocks4, sphere2500_5) run over DDS open and secured (`cmap swarm
// --secure`: PKI-DH, access control, AES-GCM-GMAC), alternately, several
// times; the medians of time to settle, the last round, the peers' CPU time
// and the bytes on the loopback interface, as the bench-security block of
// docs/BENCHMARKS.md. Writes only under --work.
#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "cmap/bench_record.h"
#include "cmap/commands.h"
#include "cmap/paths.h"
#include "peers/swarm/launcher.h"

namespace cmap::cli {
namespace {

namespace fs = std::filesystem;

struct BenchSecurityArgs {
  int repeats = 3;
  std::string work = "out/bench";
  std::string scenario_dir = "configs/scenarios";
  bool write_docs = false;
};

// One run's figures.
struct Cost {
  bool converged = false;
  double seconds = 0.0;
  double round_seconds = 0.0;
  double cpu_s = 0.0;              // every peer's user + system time
  double loopback_bytes = 0.0;     // received on lo: RTPS, UDP and IP headers included
  double serialised_bytes = 0.0;   // the peers' own count of sample bytes sent
  double final_chi2 = 0.0;
};

double ChildrenCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_CHILDREN, &usage);
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * t.tv_usec; };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

// Bytes received on the loopback interface since boot (/proc/net/dev).
double LoopbackBytes() {
  std::ifstream in("/proc/net/dev");
  std::string line;
  while (std::getline(in, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string name = line.substr(0, colon);
    name.erase(0, name.find_first_not_of(' '));
    if (name != "lo") continue;
    std::istringstream fields(line.substr(colon + 1));
    double rx_bytes = 0.0;
    fields >> rx_bytes;
    return rx_bytes;
  }
  return 0.0;
}

StatusOr<Cost> RunOnce(const peers::SwarmScenario& scenario, const std::string& out, bool secure) {
  peers::SwarmOptions options;
  options.peer_binary = DefaultPeerBinary();
  options.out_dir = out;
  options.secure = secure;
  options.verbose = false;
  const double cpu0 = ChildrenCpuSeconds(), lo0 = LoopbackBytes();
  auto r = peers::RunSwarm(scenario, options);
  if (!r.ok()) return r.status();
  Cost c{r->converged, r->seconds, r->round_seconds, ChildrenCpuSeconds() - cpu0, LoopbackBytes() - lo0, 0.0,
         r->final_chi2};
  for (const peers::RobotReport& robot : r->robots) c.serialised_bytes += static_cast<double>(robot.bytes_sent);
  return c;
}

double Median(std::vector<Cost> runs, double Cost::*field) {
  std::sort(runs.begin(), runs.end(), [field](const Cost& a, const Cost& b) { return a.*field < b.*field; });
  return runs[runs.size() / 2].*field;
}

std::string Row(const std::string& name, const char* mode, const std::vector<Cost>& runs) {
  const bool all = std::all_of(runs.begin(), runs.end(), [](const Cost& c) { return c.converged; });
  return fmt::format("| {} | {} | {} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} | {:.10g} |\n", name, mode,
                     all ? "yes" : "**no**", Median(runs, &Cost::seconds), Median(runs, &Cost::round_seconds),
                     Median(runs, &Cost::cpu_s), Median(runs, &Cost::loopback_bytes) / 1e6,
                     Median(runs, &Cost::serialised_bytes) / 1e6, Median(runs, &Cost::final_chi2));
}

StatusOr<std::string> SecuritySection(const BenchSecurityArgs& args) {
  const BenchStart start = StartBench();
  std::string t =
      "| scenario | DDS | converged | to settled s | last round s | peers' CPU s | loopback MB | "
      "serialised MB | final chi2 |\n|---|---|---|---:|---:|---:|---:|---:|---:|\n";
  for (const char* name : {"blocks4", "sphere2500_5"}) {
    auto scenario = peers::LoadSwarmScenario(fmt::format("{}/{}.yaml", args.scenario_dir, name));
    if (!scenario.ok()) return scenario.status();
    std::vector<Cost> open, secured;
    for (int i = 0; i < args.repeats; ++i) {  // alternately, so a change in load hits both
      for (bool secure : {false, true}) {
        const fs::path out = fs::path(args.work) / "security" / name / (secure ? "secure" : "open");
        std::cerr << fmt::format("cmap bench security: {} {} run {}\n", name, secure ? "secured" : "open", i + 1);
        auto cost = RunOnce(*scenario, out.string(), secure);
        if (!cost.ok()) return cost.status();
        (secure ? secured : open).push_back(*cost);
      }
    }
    t += Row(name, "open", open) + Row(name, "secured", secured);
  }
  return fmt::format(
      "## DDS Security overhead\n\n"
      "Each scenario over loopback UDP, one `cmap-peer` per robot, open (`cmap swarm --scenario "
      "configs/scenarios/<name>.yaml`) and secured (the same with `--secure`: PKI-DH authentication, "
      "signed governance and permissions, discovery, liveliness and data encrypted with AES-GCM-GMAC), "
      "alternately, {} runs each; medians. The peers' CPU is every peer process's user + system time; "
      "loopback MB is what the loopback interface received during the run (RTPS, UDP and IP headers, "
      "discovery, the security handshakes; anything else on the host's loopback too); serialised MB "
      "is the peers' own count of sample bytes sent, which security does not change.\n\n{}\n{}",
      args.repeats, t, BenchFooter(start));
}

int RunBenchSecurity(const BenchSecurityArgs& args) {
  const auto section = SecuritySection(args);
  if (!section.ok()) {
    std::cerr << "cmap bench security: " << section.status().message() << "\n";
    return 1;
  }
  std::cout << *section << std::flush;
  std::string error;
  if (args.write_docs && !UpdateBenchmarksSection("bench-security", *section, &error)) {
    std::cerr << "cmap bench security: " << error << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

void RegisterBenchSecurityCommand(CLI::App& bench, int& exit_code) {
  auto args = std::make_shared<BenchSecurityArgs>();
  CLI::App* cmd = bench.add_subcommand("security", "What DDS Security costs: open and secured teams over DDS");
  cmd->add_option("--repeats", args->repeats, "runs of each scenario, open and secured")
      ->check(CLI::Range(1, 50))
      ->capture_default_str();
  cmd->add_option("--work", args->work, "peer outputs (under <work>/security/)");
  cmd->add_option("--scenarios", args->scenario_dir, "folder of the scenario files");
  cmd->add_flag("--write-docs", args->write_docs, "record the table in docs/BENCHMARKS.md");
  cmd->callback([args, &exit_code] { exit_code = RunBenchSecurity(*args); });
}

}  // namespace cmap::cli

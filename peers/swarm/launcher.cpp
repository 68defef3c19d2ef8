#include "peers/swarm/launcher.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "io/trajectory_io.h"
#include "peers/dds/dds_transport.h"
#include "peers/peer/peer_config.h"
#include "peers/swarm/network_lab.h"
#include "peers/swarm/process.h"
#include "peers/swarm/swarm_report.h"
#include "peers/swarm/team_data.h"
#include "security/keystore.h"

namespace cmap::peers {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct PeerSlot {
  std::string name;
  RobotId robot = 0;
  std::string config_path;
  std::string out_dir;
  std::optional<ChildProcess> process;
  std::optional<ChildProcess> replay;  // --live: the robot's topics
  bool paused = false;
  bool killed = false;  // by a fault: its exit is expected
  int lab_index = -1;   // its namespace with --netns
  int false_team_matches = 0;  // its share of the scenario's
};

struct Event {
  enum class What { kKill, kStop, kContinue, kRestart, kRestartFresh, kLoss, kPartition } what;
  double at_s;
  std::string peer;
  int percent = 0;                               // kLoss; 0 ends it
  std::vector<std::vector<std::string>> groups;  // kPartition; empty heals
};

// What a peer writes of its own into its folder (its log aside): without
// them it starts from its data, as on a new computer.
void RemovePeerFiles(const std::string& out_dir) {
  std::error_code ec;
  for (const char* f : {"state.json", "status.json", "estimate.tum", "estimate.g2o", "vertex_stamps.csv"}) {
    fs::remove(fs::path(out_dir) / f, ec);
  }
}

// Progress goes to stderr, so stdout carries only the result.
std::shared_ptr<spdlog::logger> SwarmLogger(bool verbose) {
  auto logger = spdlog::get("cmap-swarm");
  if (!logger) logger = spdlog::stderr_color_mt("cmap-swarm");
  logger->set_level(verbose ? spdlog::level::info : spdlog::level::warn);
  return logger;
}

std::vector<Event> Schedule(const std::vector<Fault>& faults) {
  std::vector<Event> events;
  auto add = [&](Event::What what, double at_s, const Fault& f, bool ends) {
    Event e{what, at_s, f.peer, ends ? 0 : f.percent, {}};
    if (!ends) e.groups = f.groups;
    events.push_back(std::move(e));
  };
  for (const Fault& f : faults) {
    switch (f.kind) {
      case Fault::Kind::kKill: add(Event::What::kKill, f.at_s, f, false); break;
      case Fault::Kind::kRestart: add(Event::What::kRestart, f.at_s, f, false); break;
      case Fault::Kind::kRestartFresh: add(Event::What::kRestartFresh, f.at_s, f, false); break;
      case Fault::Kind::kPause:
        add(Event::What::kStop, f.at_s, f, false);
        add(Event::What::kContinue, f.at_s + f.duration_s, f, false);
        break;
      case Fault::Kind::kLoss:
      case Fault::Kind::kPartition: {
        const auto what = f.kind == Fault::Kind::kLoss ? Event::What::kLoss : Event::What::kPartition;
        add(what, f.at_s, f, false);
        if (f.duration_s > 0) add(what, f.at_s + f.duration_s, f, true);
        break;
      }
    }
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const Event& a, const Event& b) { return a.at_s < b.at_s; });
  return events;
}

class Launcher {
 public:
  Launcher(const SwarmScenario& scenario, const SwarmOptions& options, std::string data_folder,
           int domain)
      : scenario_(scenario),
        options_(options),
        data_folder_(std::move(data_folder)),
        domain_(domain),
        log_(SwarmLogger(options.verbose)) {}

  // With options.netns, the team's namespaces first.
  Status AddPeers();
  Status Start(PeerSlot& slot);
  Status StartReplay(PeerSlot& slot);
  // With options.secure: the team's keystore, made or reused.
  Status PrepareKeystore();
  // Runs the schedule and waits; true when the team converged.
  bool Wait(double timeout_s, double* seconds, std::string* message);
  void StopAll();
  std::vector<PeerSlot>& slots() { return slots_; }

 private:
  void Fire(const Event& e);
  void FireNetwork(const Event& e);
  std::vector<std::string> PeerArgv(const PeerSlot& slot) const;
  bool Settled(std::string* why, bool* converged);
  bool PeerFailed(std::string* why);
  PeerSlot* Find(const std::string& name);
  double Elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

  const SwarmScenario& scenario_;
  const SwarmOptions& options_;
  std::string data_folder_;
  int domain_;
  std::shared_ptr<spdlog::logger> log_;
  std::vector<PeerSlot> slots_;
  std::unique_ptr<NetworkLab> lab_;  // --netns: peer i (in team order) in lab namespace i
  std::string keystore_;             // --secure: absolute path of the team's keystore
  std::string fault_error_;          // a fault that could not be applied ends the run
  std::chrono::steady_clock::time_point t0_;
};

Status Launcher::AddPeers() {
  for (const std::string& name : scenario_.peers) {
    PeerSlot slot;
    slot.name = name;
    slot.config_path = (fs::path(scenario_.peer_config_dir) / (name + ".yaml")).string();
    auto config = LoadPeerConfig(slot.config_path);
    if (!config.ok()) return config.status();
    slot.robot = config->robot_id;
    slot.out_dir = (fs::path(options_.out_dir) / name).string();
    std::error_code ec;
    fs::create_directories(slot.out_dir, ec);
    if (ec) return IoError(fmt::format("cannot create {}: {}", slot.out_dir, ec.message()));
    // A fresh run: a state left by an earlier run would make the peer resume it.
    RemovePeerFiles(slot.out_dir);
    fs::remove(fs::path(slot.out_dir) / "peer.log", ec);
    slots_.push_back(std::move(slot));
  }
  // Spread evenly, the first peers one more, as cmap sim spreads false detections.
  const int n = static_cast<int>(slots_.size()), total = scenario_.false_team_matches;
  for (int i = 0; i < n; ++i) slots_[i].false_team_matches = total / n + (i < total % n ? 1 : 0);
  if (options_.netns) {
    auto lab = NetworkLab::Create(domain_, static_cast<int>(slots_.size()));
    if (!lab.ok()) return lab.status();
    lab_ = std::move(*lab);
    if (options_.no_multicast) CMAP_RETURN_IF_ERROR(lab_->SetMulticastBlocked(true));
    for (std::size_t i = 0; i < slots_.size(); ++i) {
      slots_[i].lab_index = static_cast<int>(i);
      log_->info("{} in namespace {} at {}", slots_[i].name, lab_->Namespace(static_cast<int>(i)),
                 lab_->Address(static_cast<int>(i)));
    }
  }
  if (options_.secure) CMAP_RETURN_IF_ERROR(PrepareKeystore());
  t0_ = std::chrono::steady_clock::now();
  for (PeerSlot& slot : slots_) CMAP_RETURN_IF_ERROR(Start(slot));
  for (PeerSlot& slot : slots_) {
    if (options_.live) CMAP_RETURN_IF_ERROR(StartReplay(slot));
  }
  return Status::Ok();
}

// An earlier run's keystore is reused when it still serves every robot:
// peers on other hosts may hold copies of it.
Status Launcher::PrepareKeystore() {
  const fs::path dir = fs::absolute(fs::path(options_.out_dir) / "keystore");
  keystore_ = dir.string();
  if (!fs::exists(dir)) {
    security::KeystoreOptions keys;
    for (const PeerSlot& slot : slots_) keys.robots.push_back(slot.robot);
    keys.topics = DdsTransport::TopicNames();
    CMAP_RETURN_IF_ERROR(security::CreateKeystore(dir, keys));
    log_->info("made the team's keystore {} (cmap keys)", keystore_);
    return Status::Ok();
  }
  for (const PeerSlot& slot : slots_) {
    const Status usable = security::CheckEnclave(dir, slot.robot);
    if (!usable.ok()) {
      return FailedPrecondition(fmt::format("--secure: the keystore {} left by an earlier run does not serve "
                                            "{}: {} (remove it to have a new one made)",
                                            keystore_, slot.name, usable.message()));
    }
  }
  log_->info("reusing the team's keystore {}", keystore_);
  return Status::Ok();
}

// In a namespace the peer speaks only through its interface; without
// multicast it announces itself to every other peer's address.
std::vector<std::string> Launcher::PeerArgv(const PeerSlot& slot) const {
  std::vector<std::string> argv;
  if (lab_) argv = lab_->ExecPrefix(slot.lab_index);
  argv.insert(argv.end(), {options_.peer_binary, "--config", slot.config_path, "--data", data_folder_,
                           "--out", slot.out_dir, "--domain", std::to_string(domain_)});
  if (!lab_) {
    argv.push_back("--loopback");
  } else {
    argv.insert(argv.end(), {"--interface", lab_->Address(slot.lab_index)});
    for (int i = 0; options_.no_multicast && i < lab_->size(); ++i) {
      if (i != slot.lab_index) argv.insert(argv.end(), {"--initial-peers", lab_->Address(i)});
    }
  }
  if (!keystore_.empty()) argv.insert(argv.end(), {"--keystore", keystore_});
  if (options_.playback_rate >= 0.0) {
    argv.insert(argv.end(), {"--rate", fmt::format("{}", options_.playback_rate)});
  }
  if (options_.online_epoch_s > 0.0) {
    argv.insert(argv.end(), {"--epoch", fmt::format("{}", options_.online_epoch_s)});
  }
  if (options_.live) argv.push_back("--live");
  if (options_.ros2_outputs) argv.push_back("--ros2");
  if (slot.false_team_matches > 0) {
    argv.insert(argv.end(), {"--false-team-matches", std::to_string(slot.false_team_matches)});
  }
  return argv;
}

// The robot's drivers, as far as its live peer can tell: its recording on
// its ROS 2 topics, in the peer's namespace and domain. The replay waits for
// the peer's readers, since volatile topics reach only readers already there.
Status Launcher::StartReplay(PeerSlot& slot) {
  std::vector<std::string> argv;
  if (lab_) argv = lab_->ExecPrefix(slot.lab_index);
  argv.insert(argv.end(), {options_.replay_binary, "replay", "--data", data_folder_, "--robot", slot.name, "--rate",
                           fmt::format("{}", options_.live_rate), "--domain", std::to_string(domain_),
                           "--wait-for-subscribers", "60"});
  if (!lab_) argv.push_back("--loopback");
  auto child = ChildProcess::Spawn(argv, (fs::path(slot.out_dir) / "replay.log").string());
  if (!child.ok()) return child.status();
  log_->info("{:7.2f} s  started {}'s replay at {}x as pid {}", Elapsed(), slot.name, options_.live_rate,
             child->pid());
  slot.replay.emplace(std::move(*child));
  return Status::Ok();
}

Status Launcher::Start(PeerSlot& slot) {
  const std::vector<std::string> argv = PeerArgv(slot);
  auto child = ChildProcess::Spawn(argv, (fs::path(slot.out_dir) / "peer.log").string());
  if (!child.ok()) return child.status();
  log_->info("{:7.2f} s  started {} (robot {}) as pid {}", Elapsed(), slot.name, slot.robot,
               child->pid());
  slot.process.emplace(std::move(*child));
  slot.paused = false;
  slot.killed = false;
  return Status::Ok();
}

PeerSlot* Launcher::Find(const std::string& name) {
  for (PeerSlot& s : slots_) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

// Network faults act on the lab (RunSwarm refuses them without one).
void Launcher::FireNetwork(const Event& e) {
  Status done;
  if (e.what == Event::What::kLoss) {
    done = lab_->SetLoss(e.percent);
    log_->info("{:7.2f} s  loss {} % on every link", Elapsed(), e.percent);
  } else {
    std::vector<std::vector<int>> groups;
    std::string text;
    for (const auto& g : e.groups) {
      groups.emplace_back();
      for (const std::string& name : g) groups.back().push_back(Find(name)->lab_index);
      text += (text.empty() ? "" : " | ") + fmt::format("{}", fmt::join(g, ","));
    }
    done = lab_->SetPartition(groups);
    log_->info("{:7.2f} s  {}", Elapsed(), groups.empty() ? "partition healed" : "partition " + text);
  }
  if (!done.ok()) fault_error_ = "network fault: " + done.message();
}

void Launcher::Fire(const Event& e) {
  if (e.what == Event::What::kLoss || e.what == Event::What::kPartition) return FireNetwork(e);
  PeerSlot* slot = Find(e.peer);
  if (!slot || !slot->process) return;
  ChildProcess& p = *slot->process;
  switch (e.what) {
    case Event::What::kKill: p.Signal(SIGKILL); slot->killed = true; break;
    case Event::What::kStop: p.Signal(SIGSTOP); slot->paused = true; break;
    case Event::What::kContinue: p.Signal(SIGCONT); slot->paused = false; break;
    case Event::What::kRestart:
    case Event::What::kRestartFresh:
      if (p.Running()) p.Stop(3.0);
      if (e.what == Event::What::kRestartFresh) {
        RemovePeerFiles(slot->out_dir);
        log_->info("{:7.2f} s  {}'s state removed", Elapsed(), slot->name);
      }
      if (Status s = Start(*slot); !s.ok()) log_->error("restart {}: {}", slot->name, s.message());
      return;
    case Event::What::kLoss:
    case Event::What::kPartition: return;  // FireNetwork
  }
  log_->info("{:7.2f} s  {} {} (pid {})", Elapsed(),
               e.what == Event::What::kKill ? "SIGKILL" : e.what == Event::What::kStop ? "SIGSTOP" : "SIGCONT",
               slot->name, p.pid());
}

// Whether a peer exited on its own (not by a fault): a configuration or data
// error that no waiting will cure. `why` gets its exit status and the last
// line of its log.
bool Launcher::PeerFailed(std::string* why) {
  for (PeerSlot& s : slots_) {
    if (!s.process || s.killed || s.process->Running()) continue;
    const auto text = ReadFileToString((fs::path(s.out_dir) / "peer.log").string());
    const std::string log = text.ok() ? *text : "";
    std::string last = log.substr(0, log.find_last_not_of('\n') + 1);
    last = last.substr(last.find_last_of('\n') + 1);
    *why = fmt::format("{} exited with status {}: {}", s.name, s.process->ExitStatus().value_or(-1), last);
    return true;
  }
  return false;
}

// Whether every running peer reports the same finished round with exactly
// the running peers live; `converged` says whether every one of them ended
// it CONVERGED or PEER_LOST.
bool Launcher::Settled(std::string* why, bool* converged) {
  *converged = true;
  std::vector<RobotId> running;
  for (PeerSlot& s : slots_) {
    if (s.process && s.process->Running() && !s.paused) running.push_back(s.robot);
  }
  std::sort(running.begin(), running.end());
  std::optional<std::uint32_t> round;
  for (PeerSlot& s : slots_) {
    if (!s.process || !s.process->Running() || s.paused) continue;
    auto text = ReadFileToString((fs::path(s.out_dir) / "status.json").string());
    if (!text.ok()) return (*why = s.name + " has written no status yet", false);
    const json j = json::parse(*text, nullptr, false);
    if (j.is_discarded() || j.value("pid", 0L) != s.process->pid()) {
      return (*why = s.name + " has no status of its current process yet", false);
    }
    const std::string termination = j.value("termination", "");
    if (!j.value("done", false)) {
      return (*why = fmt::format("{} is {} in round {}", s.name, termination, j.value("round", 0)), false);
    }
    if (termination != "CONVERGED" && termination != "PEER_LOST") {
      *converged = false;
      *why = fmt::format("{} ended round {} {}", s.name, j.value("round", 0), termination);
    }
    if (j.value("live_robots", std::vector<RobotId>{}) != running) {
      return (*why = s.name + " does not see exactly the running peers", false);
    }
    const auto r = j.value("round", 0u);
    if (round && *round != r) return (*why = "peers finished different rounds", false);
    round = r;
  }
  return !running.empty();
}

bool Launcher::Wait(double timeout_s, double* seconds, std::string* message) {
  std::vector<Event> events = Schedule(options_.faults);
  std::size_t next = 0;
  double settled_since = -1.0;
  while (Elapsed() < timeout_s) {
    if (options_.interrupted && *options_.interrupted) {
      *seconds = Elapsed();
      *message = "interrupted";
      return false;
    }
    while (next < events.size() && events[next].at_s <= Elapsed()) Fire(events[next++]);
    if (!fault_error_.empty()) {
      *seconds = Elapsed();
      *message = fault_error_;
      return false;
    }
    if (PeerFailed(message)) {
      *seconds = Elapsed();
      return false;
    }
    bool converged = false;
    if (next == events.size() && Settled(message, &converged)) {
      if (settled_since < 0.0) settled_since = Elapsed();
      if (Elapsed() - settled_since >= scenario_.settle_s) {
        *seconds = settled_since;
        if (!converged) *message = "finished without converging: " + *message;
        return converged;
      }
    } else {
      settled_since = -1.0;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  *seconds = Elapsed();
  if (next < events.size()) *message = "faults still scheduled at the timeout";
  *message = fmt::format("no convergence within {} s: {}", timeout_s, *message);
  return false;
}

// SIGTERM to every peer first, so they write their last outputs (the team
// map's files among them) side by side; then each gets its grace.
void Launcher::StopAll() {
  for (PeerSlot& s : slots_) {
    for (std::optional<ChildProcess>* p : {&s.process, &s.replay}) {
      if (*p) (*p)->Signal(SIGTERM);
    }
  }
  for (PeerSlot& s : slots_) {
    for (std::optional<ChildProcess>* p : {&s.process, &s.replay}) {
      if (*p) (*p)->Stop(20.0);
    }
  }
}

}  // namespace

StatusOr<SwarmResult> RunSwarm(const SwarmScenario& scenario, const SwarmOptions& given) {
  SwarmOptions options = given;
  options.faults.insert(options.faults.begin(), scenario.faults.begin(), scenario.faults.end());
  for (const Fault& f : options.faults) {
    if (std::string why; !FaultIsValid(f, scenario.peers, &why)) return InvalidArgument(why);
    if (f.network() && !options.netns) {
      return InvalidArgument(fmt::format("a {} fault acts on links between namespaces: it needs --netns",
                                         FaultKindName(f.kind)));
    }
  }
  if (options.no_multicast && !options.netns) return InvalidArgument("--no-multicast needs --netns");
  auto data = PrepareTeamData(scenario, options.data_override, options.out_dir);
  if (!data.ok()) return data.status();
  int domain = options.domain_id >= 0 ? options.domain_id : scenario.domain_id;
  if (domain < 0) domain = 100 + static_cast<int>(::getpid() % 133);  // 100..232
  SwarmLogger(options.verbose)->info("scenario {}: {} peers on DDS domain {}, data {}", scenario.name,
               scenario.peers.size(), domain, data->folder);

  Launcher launcher(scenario, options, data->folder, domain);
  SwarmResult result;
  result.scenario = scenario.name;
  Status started = launcher.AddPeers();
  if (started.ok()) {
    const double timeout = options.timeout_s > 0 ? options.timeout_s : scenario.timeout_s;
    result.converged = launcher.Wait(timeout, &result.seconds, &result.message);
    if (result.converged) result.message.clear();
  }
  launcher.StopAll();
  CMAP_RETURN_IF_ERROR(started);
  std::vector<PeerOutcome> outcomes;
  for (auto& slot : launcher.slots()) {
    outcomes.push_back({slot.name, slot.robot, slot.out_dir,
                        slot.process ? slot.process->ExitStatus().value_or(-1) : -1});
  }
  if (Status evaluated = EvaluateSwarm(*data, outcomes, &result); !evaluated.ok()) {
    // A peer that failed leaves nothing to evaluate; say why the run ended.
    if (result.message.empty()) return evaluated;
    return Status(evaluated.code(), evaluated.message() + "; the run ended: " + result.message);
  }
  if (options.compare_in_process) {
    auto config = LoadPeerConfig((fs::path(scenario.peer_config_dir) / (scenario.peers[0] + ".yaml")).string());
    if (!config.ok()) return config.status();
    CMAP_RETURN_IF_ERROR(CompareInProcess(*data, config->consensus, &result));
  }
  return result;
}

}  // namespace cmap::peers

#include "peers/swarm/network_lab.h"

#include <fmt/format.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

namespace cmap::peers {
namespace {

namespace fs = std::filesystem;

// Runs a system tool (found on PATH) to its end; its output joins the error
// when it fails, since ip and nft say precisely what they refused.
Status RunTool(const std::vector<std::string>& argv) {
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) return IoError(fmt::format("pipe: {}", std::strerror(errno)));
  const pid_t pid = ::fork();
  if (pid < 0) return IoError(fmt::format("fork: {}", std::strerror(errno)));
  if (pid == 0) {
    ::dup2(pipe_fds[1], STDOUT_FILENO);
    ::dup2(pipe_fds[1], STDERR_FILENO);
    ::close(pipe_fds[0]);
    ::close(pipe_fds[1]);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
  ::close(pipe_fds[1]);
  std::string output;
  char buffer[512];
  for (ssize_t n; (n = ::read(pipe_fds[0], buffer, sizeof buffer)) > 0;) output.append(buffer, static_cast<std::size_t>(n));
  ::close(pipe_fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return Status::Ok();
  std::string command;
  for (const auto& a : argv) command += (command.empty() ? "" : " ") + a;
  while (!output.empty() && output.back() == '\n') output.pop_back();
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return FailedPrecondition(fmt::format("'{}' failed ({}): {}", command, code == 127 ? "not found" : std::to_string(code),
                                 output));
}

// `name` on PATH, or in the sbin folders a non-login root shell may lack.
std::string FindTool(const std::string& name) {
  std::string dirs = std::getenv("PATH") ? std::getenv("PATH") : "";
  dirs += ":/usr/sbin:/sbin:/usr/bin:/bin";
  for (std::size_t begin = 0; begin < dirs.size();) {
    const std::size_t end = std::min(dirs.find(':', begin), dirs.size());
    const fs::path candidate = fs::path(dirs.substr(begin, end - begin)) / name;
    if (end > begin && ::access(candidate.c_str(), X_OK) == 0) return candidate.string();
    begin = end + 1;
  }
  return name;
}

bool NamespaceExists(const std::string& name) { return fs::exists(fs::path("/run/netns") / name); }
bool LinkExists(const std::string& name) { return fs::exists(fs::path("/sys/class/net") / name); }

std::string HostSide(int tag, int i) { return fmt::format("cm{}h{}", tag, i); }
std::string PeerSide(int tag, int i) { return fmt::format("cm{}n{}", tag, i); }

}  // namespace

Status CheckNetworkLabSupport() {
  if (::geteuid() != 0) return FailedPrecondition("network namespaces need root (CAP_NET_ADMIN)");
  CMAP_RETURN_IF_ERROR(RunTool({"ip", "-V"}));
  CMAP_RETURN_IF_ERROR(RunTool({"nft", "--version"}));
  const std::string probe = fmt::format("cmapprobe{}", ::getpid());
  CMAP_RETURN_IF_ERROR(RunTool({"ip", "netns", "add", probe}));
  return RunTool({"ip", "netns", "del", probe});
}

StatusOr<std::unique_ptr<NetworkLab>> NetworkLab::Create(int tag, int peers) {
  if (tag < 0 || tag > 250) return InvalidArgument(fmt::format("network lab tag {} (expected 0..250)", tag));
  if (peers < 1 || peers > 200) return InvalidArgument(fmt::format("network lab of {} peers (expected 1..200)", peers));
  const std::string bridge = fmt::format("cmbr{}", tag);
  std::vector<std::string> taken;
  if (LinkExists(bridge)) taken.push_back("ip link del " + bridge);
  for (int i = 0; i < peers; ++i) {
    const std::string ns = fmt::format("cmap{}p{}", tag, i);
    if (NamespaceExists(ns)) taken.push_back("ip netns del " + ns);
    if (LinkExists(HostSide(tag, i))) taken.push_back("ip link del " + HostSide(tag, i));
  }
  if (!taken.empty()) {
    std::string how;
    for (const auto& t : taken) how += (how.empty() ? "" : "; ") + t;
    return FailedPrecondition(fmt::format("network lab {} exists already (left by a crashed run?); remove it with: {}", tag, how));
  }
  std::string pattern = (fs::temp_directory_path() / fmt::format("cmap_lab{}_XXXXXX", tag)).string();
  if (::mkdtemp(pattern.data()) == nullptr) return IoError(fmt::format("mkdtemp {}: {}", pattern, std::strerror(errno)));
  std::unique_ptr<NetworkLab> lab(new NetworkLab(tag, pattern));
  // From here on the destructor removes whatever was made, also on failure.
  CMAP_RETURN_IF_ERROR(RunTool({"ip", "link", "add", bridge, "type", "bridge", "mcast_snooping", "0"}));
  lab->bridge_ = bridge;
  CMAP_RETURN_IF_ERROR(RunTool({"ip", "link", "set", bridge, "up"}));
  for (int i = 0; i < peers; ++i) CMAP_RETURN_IF_ERROR(lab->AddPeer(i));
  CMAP_RETURN_IF_ERROR(lab->ApplyRules());
  return lab;
}

Status NetworkLab::AddPeer(int i) {
  const std::string ns = fmt::format("cmap{}p{}", tag_, i);
  const std::string address = fmt::format("10.200.{}.{}", tag_, i + 1);
  const std::string host = HostSide(tag_, i), peer = PeerSide(tag_, i);
  CMAP_RETURN_IF_ERROR(RunTool({"ip", "netns", "add", ns}));
  names_.push_back(ns);
  addresses_.push_back(address);
  CMAP_RETURN_IF_ERROR(RunTool({"ip", "link", "add", host, "type", "veth", "peer", "name", peer, "netns", ns}));
  CMAP_RETURN_IF_ERROR(RunTool({"ip", "link", "set", host, "master", bridge_, "up"}));
  const auto in = ExecPrefix(i);
  auto run_in = [&](std::vector<std::string> argv) {
    argv.insert(argv.begin(), in.begin(), in.end());
    return RunTool(argv);
  };
  CMAP_RETURN_IF_ERROR(run_in({"ip", "link", "set", "lo", "up"}));
  CMAP_RETURN_IF_ERROR(run_in({"ip", "addr", "add", address + "/24", "dev", peer}));
  CMAP_RETURN_IF_ERROR(run_in({"ip", "link", "set", peer, "up"}));
  // SPDP announces to 239.255.0.1: without a route the send fails.
  return run_in({"ip", "route", "add", "224.0.0.0/4", "dev", peer});
}

std::vector<std::string> NetworkLab::ExecPrefix(int i) const {
  static const std::string ip = FindTool("ip");
  return {ip, "netns", "exec", Namespace(i)};
}

Status NetworkLab::SetLoss(int percent) {
  if (percent < 0 || percent > 100) return InvalidArgument(fmt::format("loss of {} % (expected 0..100)", percent));
  loss_percent_ = percent;
  return ApplyRules();
}

Status NetworkLab::SetPartition(const std::vector<std::vector<int>>& groups) {
  std::set<int> seen;
  for (const auto& g : groups) {
    for (int i : g) {
      if (i < 0 || i >= size()) return InvalidArgument(fmt::format("partition names peer {} of {}", i, size()));
      if (!seen.insert(i).second) return InvalidArgument(fmt::format("partition names peer {} twice", i));
    }
  }
  groups_ = groups;
  return ApplyRules();
}

Status NetworkLab::SetMulticastBlocked(bool blocked) {
  multicast_blocked_ = blocked;
  return ApplyRules();
}

// One table per namespace, replaced whole (add, delete, define in one nft
// transaction), so a rule never lingers after its fault ends.
Status NetworkLab::ApplyRules() {
  for (int i = 0; i < size(); ++i) {
    const std::string dev = PeerSide(tag_, i);
    std::string input, output;
    const auto holds_me = [i](const std::vector<int>& g) { return std::find(g.begin(), g.end(), i) != g.end(); };
    const bool grouped = std::any_of(groups_.begin(), groups_.end(), holds_me);  // else: hears everyone
    for (const auto& group : groups_) {
      if (!grouped || holds_me(group)) continue;
      std::string set;
      for (int j : group) set += (set.empty() ? "" : ", ") + Address(j);
      input += fmt::format("    iifname \"{}\" ip saddr {{ {} }} drop\n", dev, set);
    }
    if (loss_percent_ == 100) {
      input += fmt::format("    iifname \"{}\" drop\n", dev);
    } else if (loss_percent_ > 0) {
      input += fmt::format("    iifname \"{}\" numgen random mod 100 < {} drop\n", dev, loss_percent_);
    }
    if (multicast_blocked_) output += fmt::format("    oifname \"{}\" ip daddr 224.0.0.0/4 drop\n", dev);
    const std::string script = fmt::format(
        "table inet cmap_lab\ndelete table inet cmap_lab\ntable inet cmap_lab {{\n"
        "  chain input {{\n    type filter hook input priority 0; policy accept;\n{}  }}\n"
        "  chain output {{\n    type filter hook output priority 0; policy accept;\n{}  }}\n}}\n",
        input, output);
    const std::string path = (fs::path(scratch_) / fmt::format("rules{}.nft", i)).string();
    std::ofstream(path) << script;
    std::vector<std::string> argv = ExecPrefix(i);
    argv.insert(argv.end(), {"nft", "-f", path});
    CMAP_RETURN_IF_ERROR(RunTool(argv));
  }
  return Status::Ok();
}

// Best effort: a teardown never throws; the bridge goes last.
void NetworkLab::TearDown() {
  // A namespace goes when its last user does, in the kernel's own time, and
  // its veth pair with it; deleting the host end first is immediate, so a
  // next lab of the same tag finds the names free.
  for (int i = 0; i < size(); ++i) (void)RunTool({"ip", "link", "del", HostSide(tag_, i)});
  for (const std::string& ns : names_) (void)RunTool({"ip", "netns", "del", ns});
  names_.clear();
  if (!bridge_.empty()) (void)RunTool({"ip", "link", "del", bridge_});
  bridge_.clear();
  std::error_code ec;
  fs::remove_all(scratch_, ec);  // the lab's own mkdtemp folder
}

NetworkLab::~NetworkLab() { TearDown(); }

}  // namespace cmap::peers

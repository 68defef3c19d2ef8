#include "peers/swarm/scenario.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <set>

#include "io/dataset_yaml.h"

namespace cmap::peers {
namespace {

bool ParseDouble(const std::string& text, double* out) {
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), *out);
  return ec == std::errc() && ptr == text.data() + text.size();
}

StatusOr<Fault::Kind> ParseKind(const std::string& text) {
  if (text == "kill") return Fault::Kind::kKill;
  if (text == "pause") return Fault::Kind::kPause;
  if (text == "restart") return Fault::Kind::kRestart;
  if (text == "restart-fresh") return Fault::Kind::kRestartFresh;
  if (text == "loss") return Fault::Kind::kLoss;
  if (text == "partition") return Fault::Kind::kPartition;
  return InvalidArgument(fmt::format("fault kind '{}' (expected kill, pause, restart, restart-fresh, loss or partition)", text));
}

Status ReadFaults(YamlMapReader& swarm, std::vector<Fault>* faults) {
  const YAML::Node list = swarm.Child("faults", false);
  if (!list.IsDefined()) return swarm.status();
  if (!list.IsSequence()) return InvalidArgument(swarm.Where("faults") + " must be a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    YamlMapReader r(list[i], fmt::format("swarm.faults[{}]", i), swarm.file());
    std::string kind;
    Fault f;
    r.Required("kind", &kind);
    auto k = ParseKind(kind);
    if (!k.ok()) return InvalidArgument(r.Where("kind") + ": " + k.status().message());
    f.kind = *k;
    if (f.kind == Fault::Kind::kLoss) r.Required("percent", &f.percent);
    else if (f.kind == Fault::Kind::kPartition) r.Required("groups", &f.groups);
    else r.Required("peer", &f.peer);
    r.Required("at_s", &f.at_s).Optional("duration_s", &f.duration_s);
    CMAP_RETURN_IF_ERROR(r.Finish());
    faults->push_back(f);
  }
  return Status::Ok();
}

}  // namespace

const char* FaultKindName(Fault::Kind kind) {
  switch (kind) {
    case Fault::Kind::kKill: return "kill";
    case Fault::Kind::kPause: return "pause";
    case Fault::Kind::kRestart: return "restart";
    case Fault::Kind::kRestartFresh: return "restart-fresh";
    case Fault::Kind::kLoss: return "loss";
    case Fault::Kind::kPartition: return "partition";
  }
  return "unknown";
}

namespace {

// "@SECONDS:DURATION" after a network fault; both optional for loss (from
// the start, to the end), required for a partition.
Status ParseWindow(const std::string& text, const std::string& window, Fault* f) {
  const auto colon = window.find(':');
  if (colon == std::string::npos || !ParseDouble(window.substr(0, colon), &f->at_s) ||
      !ParseDouble(window.substr(colon + 1), &f->duration_s)) {
    return InvalidArgument(fmt::format("'{}': expected ...@SECONDS:DURATION", text));
  }
  return Status::Ok();
}

StatusOr<Fault> ParseNetworkFault(Fault f, const std::string& text) {
  const auto at = text.find('@');
  const std::string what = text.substr(0, at);
  if (at != std::string::npos) CMAP_RETURN_IF_ERROR(ParseWindow(text, text.substr(at + 1), &f));
  if (f.kind == Fault::Kind::kLoss) {
    const std::string number = !what.empty() && what.back() == '%' ? what.substr(0, what.size() - 1) : what;
    const auto [ptr, ec] = std::from_chars(number.data(), number.data() + number.size(), f.percent);
    if (ec != std::errc() || ptr != number.data() + number.size()) {
      return InvalidArgument(fmt::format("'{}': expected PERCENT%[@SECONDS:DURATION]", text));
    }
    return f;
  }
  if (at == std::string::npos) return InvalidArgument(fmt::format("'{}': expected A,B|C,D@SECONDS:DURATION", text));
  std::size_t begin = 0;
  while (begin <= what.size()) {
    const std::size_t bar = std::min(what.find('|', begin), what.size());
    std::vector<std::string> group;
    std::size_t b = begin;
    while (b < bar) {
      const std::size_t comma = std::min(what.find(',', b), bar);
      if (comma > b) group.push_back(what.substr(b, comma - b));
      b = comma + 1;
    }
    f.groups.push_back(std::move(group));
    begin = bar + 1;
  }
  return f;
}

}  // namespace

StatusOr<Fault> ParseFault(Fault::Kind kind, const std::string& text) {
  Fault f;
  f.kind = kind;
  if (f.network()) return ParseNetworkFault(f, text);
  const auto at = text.find('@');
  if (at == std::string::npos || at == 0) {
    return InvalidArgument(fmt::format("'{}': expected PEER@SECONDS{}", text,
                                       kind == Fault::Kind::kPause ? ":DURATION" : ""));
  }
  f.peer = text.substr(0, at);
  std::string when = text.substr(at + 1);
  if (kind == Fault::Kind::kPause) {
    const auto colon = when.find(':');
    if (colon == std::string::npos || !ParseDouble(when.substr(colon + 1), &f.duration_s)) {
      return InvalidArgument(fmt::format("'{}': expected PEER@SECONDS:DURATION", text));
    }
    when = when.substr(0, colon);
  }
  if (!ParseDouble(when, &f.at_s)) return InvalidArgument(fmt::format("'{}': bad time", text));
  return f;
}

bool FaultIsValid(const Fault& f, const std::vector<std::string>& peers, std::string* why) {
  auto fail = [&](std::string m) {
    *why = fmt::format("{} fault: {}", FaultKindName(f.kind), m);
    return false;
  };
  auto known = [&](const std::string& p) { return std::find(peers.begin(), peers.end(), p) != peers.end(); };
  if (!(f.at_s >= 0 && f.duration_s >= 0)) return fail("at_s and duration_s must be >= 0");
  if (f.kind == Fault::Kind::kPause && !(f.duration_s > 0)) return fail("a pause needs duration_s > 0");
  if (f.kind == Fault::Kind::kLoss) {
    return f.percent >= 0 && f.percent <= 100 ? true : fail(fmt::format("percent {} is outside 0..100", f.percent));
  }
  if (f.kind == Fault::Kind::kPartition) {
    if (f.groups.size() < 2) return fail("a partition needs two groups or more (A,B|C,D)");
    std::set<std::string> seen;
    for (const auto& g : f.groups) {
      if (g.empty()) return fail("a partition group is empty");
      for (const auto& p : g) {
        if (!known(p)) return fail(fmt::format("'{}' is not in team.peers", p));
        if (!seen.insert(p).second) return fail(fmt::format("'{}' is in two groups", p));
      }
    }
    return true;
  }
  return known(f.peer) ? true : fail(fmt::format("'{}' is not in team.peers", f.peer));
}

bool SwarmScenario::IsValid(std::string* why) const {
  auto fail = [why](std::string m) {
    if (why) *why = std::move(m);
    return false;
  };
  const int sources = !g2o_folder.empty() + !g2o_file.empty() + !dataset.empty();
  if (sources > 1) return fail("give only one of data.g2o_folder, data.g2o_file and data.dataset");
  if (sources == 0 && !simulation) return fail("give one of data.g2o_folder, data.g2o_file and data.dataset");
  if (!g2o_file.empty() && split_robots < 1) return fail("data.g2o_file needs split_robots >= 1");
  if (peers.empty()) return fail("team.peers is empty");
  if (domain_id < -1 || domain_id > 232) return fail("swarm.domain_id must be -1 or 0..232");
  if (!(timeout_s > 0 && settle_s >= 0)) return fail("swarm.timeout_s must be > 0, settle_s >= 0");
  if (false_team_matches < 0 || false_team_matches > 100000) return fail("outliers.false_team_matches must be in [0, 100000]");
  for (const Fault& f : faults) {
    if (std::string bad; !FaultIsValid(f, peers, &bad)) return fail(bad);
  }
  return true;
}

StatusOr<SwarmScenario> LoadSwarmScenario(const std::string& path) {
  auto node = LoadYamlFile(path);
  if (!node.ok()) return node.status();
  SwarmScenario s;
  YamlMapReader top(*node, "", path);
  top.Required("name", &s.name);
  // A simulation scenario (src/simulation/scenario.h): its own sections are
  // cmap sim's business; the swarm runs on the recording cmap sim made of it.
  s.simulation = top.Has("robots");
  for (const char* key : {"seed", "duration_s", "world", "robots", "recording"}) {
    if (s.simulation) (void)top.Child(key, false);
  }
  if (const YAML::Node node = top.Child("outliers", false); s.simulation && node.IsDefined()) {
    YamlMapReader outliers(node, "outliers", path);
    outliers.Optional("false_team_matches", &s.false_team_matches);
    (void)outliers.Child("false_detections", false);  // in the recording already
    CMAP_RETURN_IF_ERROR(outliers.Finish());
  }
  if (const YAML::Node node = top.Child("data", !s.simulation); node.IsDefined()) {
    YamlMapReader data(node, "data", path);
    data.Optional("g2o_folder", &s.g2o_folder).Optional("g2o_file", &s.g2o_file)
        .Optional("split_robots", &s.split_robots).Optional("ground_truth_g2o", &s.ground_truth_g2o)
        .Optional("dataset", &s.dataset);
    CMAP_RETURN_IF_ERROR(data.Finish());
  }
  YamlMapReader team(top.Child("team", true), "team", path);
  team.Optional("name", &s.team_name).Required("peers", &s.peers);
  CMAP_RETURN_IF_ERROR(team.Finish());
  if (const YAML::Node node = top.Child("swarm", false); node.IsDefined()) {
    YamlMapReader swarm(node, "swarm", path);
    swarm.Optional("peer_config_dir", &s.peer_config_dir).Optional("domain_id", &s.domain_id)
        .Optional("timeout_s", &s.timeout_s).Optional("settle_s", &s.settle_s);
    CMAP_RETURN_IF_ERROR(ReadFaults(swarm, &s.faults));
    CMAP_RETURN_IF_ERROR(swarm.Finish());
  }
  CMAP_RETURN_IF_ERROR(top.Finish());
  std::string why;
  if (!s.IsValid(&why)) return InvalidArgument(fmt::format("{}: {}", path, why));
  return s;
}

}  // namespace cmap::peers

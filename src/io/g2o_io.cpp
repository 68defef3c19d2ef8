#include "io/g2o_io.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "graph/information.h"
#include "graph/initialization.h"
#include "io/trajectory_io.h"

namespace cmap {
namespace {

// Splits a line into whitespace-separated tokens without copying.
std::vector<std::string_view> Tokens(std::string_view line) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    size_t j = i;
    while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

bool ParseKey(std::string_view s, Key* key) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *key);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool ParseDouble(std::string_view s, double* v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(*v);
}

struct RawEdge {
  PoseConstraint constraint;
  int line = 0;
};

// Everything a file holds, before any of it enters a PoseGraph.
struct RawFile {
  std::map<Key, Pose3> vertices;
  std::vector<RawEdge> edges;
  std::vector<Key> fixed;
  int skipped_lines = 0;
};

bool IsSupportedTag(std::string_view tag) {
  return tag == "VERTEX_SE3:QUAT" || tag == "EDGE_SE3:QUAT" || tag == "EDGE_SE3_PRIOR" ||
         tag == "FIX" || tag == "PARAMS_SE3OFFSET";
}

class LineParser {
 public:
  LineParser(const std::string& source, int line) : source_(source), line_(line) {}

  Status Error(const std::string& what) const {
    return InvalidArgument(fmt::format("{}:{}: {}", source_, line_, what));
  }

  Status Numbers(const std::vector<std::string_view>& tok, size_t first, size_t count,
                 double* out) const {
    for (size_t i = 0; i < count; ++i) {
      if (!ParseDouble(tok[first + i], &out[i])) {
        return Error(fmt::format("'{}' is not a finite number", std::string(tok[first + i])));
      }
    }
    return Status::Ok();
  }

  Status PoseFrom(const double* v, Pose3* pose) const {
    const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
    if (std::abs(q.norm() - 1.0) > 1e-3) {
      return Error(fmt::format("quaternion norm {} is not 1", q.norm()));
    }
    *pose = Pose3(q.normalized(), Eigen::Vector3d(v[0], v[1], v[2]));
    return Status::Ok();
  }

  Status Count(const std::vector<std::string_view>& tok, size_t expected) const {
    if (tok.size() != expected) {
      return Error(fmt::format("{} expects {} values after the tag, found {}", std::string(tok[0]),
                               expected - 1, tok.size() - 1));
    }
    return Status::Ok();
  }

 private:
  const std::string& source_;
  int line_;
};

Status ParseLine(const std::vector<std::string_view>& tok, const LineParser& p, int line,
                 RawFile* file) {
  const std::string_view tag = tok[0];
  if (tag == "VERTEX_SE3:QUAT") {
    CMAP_RETURN_IF_ERROR(p.Count(tok, 9));
    Key id;
    if (!ParseKey(tok[1], &id)) return p.Error("bad vertex id");
    double v[7];
    CMAP_RETURN_IF_ERROR(p.Numbers(tok, 2, 7, v));
    Pose3 pose;
    CMAP_RETURN_IF_ERROR(p.PoseFrom(v, &pose));
    if (!file->vertices.emplace(id, pose).second) {
      return p.Error(fmt::format("duplicate vertex {}", id));
    }
    return Status::Ok();
  }
  const bool prior = tag == "EDGE_SE3_PRIOR";
  if (tag == "EDGE_SE3:QUAT" || prior) {
    CMAP_RETURN_IF_ERROR(p.Count(tok, 31));
    RawEdge edge;
    edge.line = line;
    PoseConstraint& c = edge.constraint;
    Key second;
    if (!ParseKey(tok[1], &c.to) || !ParseKey(tok[2], &second)) return p.Error("bad vertex id");
    if (prior) {
      if (second != 0) return p.Error("EDGE_SE3_PRIOR supports only parameter 0 (identity offset)");
      c.from = kEnuBaseKey;
    } else {
      c.from = c.to;
      c.to = second;
      if (c.from == c.to) return p.Error("edge joins a vertex to itself");
    }
    double v[28];
    CMAP_RETURN_IF_ERROR(p.Numbers(tok, 3, 28, v));
    CMAP_RETURN_IF_ERROR(p.PoseFrom(v, &c.T_from_to));
    Eigen::Matrix<double, 21, 1> upper;
    for (int i = 0; i < 21; ++i) upper(i) = v[7 + i];
    c.information = FromUpperTriangle(upper);
    c.kind = ClassifyConstraint(c.from, c.to);
    file->edges.push_back(edge);
    return Status::Ok();
  }
  if (tag == "FIX") {
    for (size_t i = 1; i < tok.size(); ++i) {
      Key id;
      if (!ParseKey(tok[i], &id)) return p.Error("bad vertex id in FIX");
      file->fixed.push_back(id);
    }
    return Status::Ok();
  }
  if (tag == "PARAMS_SE3OFFSET") {
    CMAP_RETURN_IF_ERROR(p.Count(tok, 9));
    double v[8];
    CMAP_RETURN_IF_ERROR(p.Numbers(tok, 1, 8, v));
    const bool identity = v[0] == 0 && v[1] == 0 && v[2] == 0 && v[3] == 0 && v[4] == 0 &&
                          v[5] == 0 && v[6] == 0 && v[7] == 1;
    if (!identity) return p.Error("only the identity PARAMS_SE3OFFSET 0 is supported");
    return Status::Ok();
  }
  return p.Error(fmt::format("unsupported tag '{}'", std::string(tag)));
}

// Applies the information policy to every edge; strict mode reports the
// first few offenders and how many there are in all.
Status CheckEdgeInformation(const std::string& source, InformationPolicy policy,
                            std::vector<RawEdge>* edges, int* repaired) {
  std::vector<std::string> offenders;
  int count = 0;
  for (auto& e : *edges) {
    const Status s = CheckInformation(e.constraint.information);
    if (s.ok()) continue;
    ++count;
    if (policy == InformationPolicy::kRepair) {
      e.constraint.information = RepairInformation(e.constraint.information);
      continue;
    }
    if (offenders.size() < 3) {
      offenders.push_back(fmt::format("line {} ({}->{}: {})", e.line,
                                      KeyToString(e.constraint.from), KeyToString(e.constraint.to),
                                      s.message()));
    }
  }
  *repaired = policy == InformationPolicy::kRepair ? count : 0;
  if (policy == InformationPolicy::kStrict && count > 0) {
    std::string list;
    for (const auto& o : offenders) list += "\n  " + o;
    return InvalidArgument(fmt::format(
        "{}: {} of {} edges have an information matrix that is not symmetric positive definite; "
        "first:{}\n(use --information repair to keep their diagonal blocks and clamp them)",
        source, count, edges->size(), list));
  }
  return Status::Ok();
}

StatusOr<G2oReadResult> BuildGraph(RawFile file, const std::string& source, int repaired) {
  G2oReadResult result;
  result.repaired_information = repaired;
  std::vector<PoseConstraint> constraints;
  constraints.reserve(file.edges.size());
  std::set<Key> referenced;
  for (const auto& e : file.edges) {
    constraints.push_back(e.constraint);
    if (e.constraint.from != kEnuBaseKey) referenced.insert(e.constraint.from);
    referenced.insert(e.constraint.to);
  }
  std::map<Key, Pose3> known = file.vertices;
  if (known.empty() && !referenced.empty()) known.emplace(*referenced.begin(), Pose3());
  const std::map<Key, Pose3> poses = ChainPoses(known, constraints);
  for (Key k : referenced) {
    if (!poses.count(k)) {
      return InvalidArgument(fmt::format(
          "{}: vertex {} has no VERTEX line and no edge reaches it from the defined vertices",
          source, KeyToString(k)));
    }
  }
  result.initialised_vertices = static_cast<int>(poses.size() - file.vertices.size());
  for (const auto& [key, pose] : poses) CMAP_RETURN_IF_ERROR(result.graph.AddPose(key, pose));
  for (size_t i = 0; i < constraints.size(); ++i) {
    if (Status s = result.graph.AddConstraint(constraints[i]); !s.ok()) {
      return InvalidArgument(fmt::format("{}:{}: {}", source, file.edges[i].line, s.message()));
    }
  }
  for (Key k : file.fixed) {
    if (!result.graph.SetFixed(k).ok()) {
      return InvalidArgument(fmt::format("{}: FIX names unknown vertex {}", source, k));
    }
  }
  return result;
}

StatusOr<RawFile> ParseRaw(const std::string& text, const std::string& source,
                           bool skip_unknown_lines) {
  RawFile file;
  size_t begin = 0;
  int line = 0;
  while (begin <= text.size()) {
    size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    ++line;
    const auto tok = Tokens(std::string_view(text).substr(begin, end - begin));
    if (!tok.empty() && tok[0][0] != '#' && skip_unknown_lines && !IsSupportedTag(tok[0])) {
      ++file.skipped_lines;
    } else if (!tok.empty() && tok[0][0] != '#') {
      CMAP_RETURN_IF_ERROR(ParseLine(tok, LineParser(source, line), line, &file));
    }
    begin = end + 1;
  }
  return file;
}

}  // namespace

StatusOr<G2oReadResult> ParseG2o(const std::string& text, const std::string& source,
                                 const G2oReadOptions& options) {
  auto file = ParseRaw(text, source, options.skip_unknown_lines);
  if (!file.ok()) return file.status();
  int repaired = 0;
  CMAP_RETURN_IF_ERROR(CheckEdgeInformation(source, options.information, &file->edges, &repaired));
  const int skipped = file->skipped_lines;
  auto result = BuildGraph(std::move(*file), source, repaired);
  if (result.ok()) result->skipped_lines = skipped;
  return result;
}

StatusOr<G2oReadResult> ReadG2o(const std::string& path, const G2oReadOptions& options) {
  auto text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  return ParseG2o(*text, path, options);
}

std::string FormatG2o(const PoseGraph& graph) {
  std::string out;
  for (const auto& [key, T] : graph.poses()) {
    const auto& t = T.translation;
    const auto& q = T.rotation;
    out += fmt::format("VERTEX_SE3:QUAT {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n",
                       key, t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
  }
  if (graph.HasAbsoluteConstraints()) out += "PARAMS_SE3OFFSET 0 0 0 0 0 0 0 1\n";
  for (const auto& c : graph.constraints()) {
    const auto& t = c.T_from_to.translation;
    const auto& q = c.T_from_to.rotation;
    if (c.from == kEnuBaseKey) {
      out += fmt::format("EDGE_SE3_PRIOR {} 0", c.to);
    } else {
      out += fmt::format("EDGE_SE3:QUAT {} {}", c.from, c.to);
    }
    out += fmt::format(" {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}", t.x(), t.y(),
                       t.z(), q.x(), q.y(), q.z(), q.w());
    const auto upper = UpperTriangle(c.information);
    for (int i = 0; i < 21; ++i) out += fmt::format(" {:.17g}", upper(i));
    out += '\n';
  }
  for (Key k : graph.fixed()) out += fmt::format("FIX {}\n", k);
  return out;
}

Status WriteG2o(const std::string& path, const PoseGraph& graph) {
  return WriteFileAtomically(path, FormatG2o(graph));
}

namespace {

// Robot k's file: its vertices, inner edges, and separators to others.
StatusOr<RobotSubgraph> ReadRobotFile(const std::string& path, RobotId robot,
                                      const G2oReadOptions& options, int* repaired, int* skipped) {
  auto text = ReadFileToString(path);
  if (!text.ok()) return text.status();
  auto raw = ParseRaw(*text, path, options.skip_unknown_lines);
  if (!raw.ok()) return raw.status();
  CMAP_RETURN_IF_ERROR(CheckEdgeInformation(path, options.information, &raw->edges, repaired));
  *skipped = raw->skipped_lines;
  for (const auto& [key, pose] : raw->vertices) {
    if (KeyRobot(key) != robot) {
      return InvalidArgument(fmt::format("{}: vertex {} does not belong to robot {} ('{}')", path,
                                         KeyToString(key), robot, *RobotChar(robot)));
    }
  }
  RobotSubgraph sub;
  sub.robot = robot;
  RawFile inner;
  inner.vertices = std::move(raw->vertices);
  inner.fixed = std::move(raw->fixed);
  for (auto& e : raw->edges) {
    const auto a = e.constraint.from == kEnuBaseKey ? robot : KeyRobot(e.constraint.from);
    const auto b = KeyRobot(e.constraint.to);
    if (!a || !b) {
      return InvalidArgument(fmt::format("{}:{}: edge key carries no robot character", path, e.line));
    }
    if (*a == robot && *b == robot) {
      inner.edges.push_back(e);
    } else if (*a == robot || *b == robot) {
      e.constraint.kind = ConstraintKind::kSeparator;
      sub.separators.push_back(e.constraint);
    } else {
      return InvalidArgument(fmt::format("{}:{}: edge {}->{} does not touch robot {}", path, e.line,
                                         KeyToString(e.constraint.from),
                                         KeyToString(e.constraint.to), robot));
    }
  }
  auto built = BuildGraph(std::move(inner), path, 0);
  if (!built.ok()) return built.status();
  sub.inner = std::move(built->graph);
  return sub;
}

}  // namespace

StatusOr<MultiRobotGraph> ReadMultiRobotFolder(const std::string& dir,
                                               const G2oReadOptions& options) {
  MultiRobotGraph team;
  for (RobotId r = 0;; ++r) {
    const std::string path = (std::filesystem::path(dir) / fmt::format("{}.g2o", r)).string();
    if (!std::filesystem::exists(path)) break;
    if (r >= kMaxRobots) return InvalidArgument(fmt::format("{}: more than {} robots", dir, kMaxRobots));
    int repaired = 0, skipped = 0;
    auto sub = ReadRobotFile(path, r, options, &repaired, &skipped);
    if (!sub.ok()) return sub.status();
    team.repaired_information += repaired;
    team.skipped_lines += skipped;
    team.robots.push_back(std::move(*sub));
  }
  if (team.robots.empty()) return NotFound(fmt::format("{}: no 0.g2o", dir));
  ReconcileSeparators(&team.robots, &team.warnings);
  return team;
}

StatusOr<PoseGraph> MergeSubgraphs(const MultiRobotGraph& team) {
  return MergeSubgraphs(team.robots);
}

StatusOr<G2oReadResult> ReadGraph(const std::string& file_or_dir, const G2oReadOptions& options) {
  if (!std::filesystem::is_directory(file_or_dir)) return ReadG2o(file_or_dir, options);
  auto team = ReadMultiRobotFolder(file_or_dir, options);
  if (!team.ok()) return team.status();
  G2oReadResult result;
  result.warnings = team->warnings;
  auto merged = MergeSubgraphs(team->robots, &result.warnings);
  if (!merged.ok()) return merged.status();
  result.graph = std::move(*merged);
  result.repaired_information = team->repaired_information;
  result.skipped_lines = team->skipped_lines;
  return result;
}

}  // namespace cmap

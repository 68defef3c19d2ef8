// g2o SE(3) pose-graph files, single-robot and multi-robot folders.
//
// Supported lines: `VERTEX_SE3:QUAT id x y z qx qy qz qw`,
// `EDGE_SE3:QUAT i j x y z qx qy qz qw I11 I12 .. I66` (21 values: the upper
// triangle, row-major, of the 6x6 information matrix in [translation;
// rotation] order), `FIX id ...`, and for absolute constraints
// `EDGE_SE3_PRIOR id 0 x y z qx qy qz qw I..` with an identity
// `PARAMS_SE3OFFSET 0 0 0 0 0 0 0 1`. Blank lines and '#' comments are
// skipped; any other tag is an error.
//
// Vertices that edges name but no VERTEX line defines (whole files, such as
// CSAIL or the iSAM conversions, have none) are initialised by chaining
// odometry outward from the defined ones, or from the lowest id at the
// identity when there are none.
//
// Failures (all as INVALID_ARGUMENT or NOT_FOUND, naming file and 1-based
// line): a missing file, an unknown tag, a wrong number of values, a
// non-numeric or non-finite value, a non-unit quaternion, a duplicate vertex,
// a self-loop, a vertex no edge reaches from the initialised ones. With
// InformationPolicy::kStrict, a file holding any information matrix that is not
// symmetric positive definite is refused, naming the first offending edges and
// the count. Nothing half-read is ever returned.
#pragma once

#include <string>
#include <vector>

#include "common/status.h"
#include "graph/pose_graph.h"
#include "graph/robot_subgraph.h"

namespace cmap {

enum class InformationPolicy {
  kStrict,  // refuse a file with any non-positive-definite information matrix
  kRepair,  // repair those matrices (graph/information.h) and count them
};

struct G2oReadOptions {
  InformationPolicy information = InformationPolicy::kStrict;
  // Skip (and count) lines whose first token is not a supported tag instead
  // of refusing the file: upstream files carry such fragments (the truncated
  // `multirobot_outliers_pcm/.../spoiled/simulation/example_2robots/1.g2o`
  // line 16). A malformed line with a supported tag is still an error.
  bool skip_unknown_lines = false;
};

struct G2oReadResult {
  PoseGraph graph;
  int repaired_information = 0;   // edges whose information matrix was repaired
  int initialised_vertices = 0;   // vertices placed by chaining odometry
  int skipped_lines = 0;          // unknown-tag lines (G2oReadOptions::skip_unknown_lines)
  // A folder's separators whose two copies differ (MergeSubgraphs says
  // which copy it used).
  std::vector<std::string> warnings;
};

StatusOr<G2oReadResult> ReadG2o(const std::string& path, const G2oReadOptions& options = {});
// Parses g2o text; `source` names it in error messages.
StatusOr<G2oReadResult> ParseG2o(const std::string& text, const std::string& source,
                                 const G2oReadOptions& options = {});

// Writes every pose, constraint and fixed vertex of `graph` (atomically).
Status WriteG2o(const std::string& path, const PoseGraph& graph);
std::string FormatG2o(const PoseGraph& graph);

struct MultiRobotGraph {
  std::vector<RobotSubgraph> robots;  // ordered by robot id
  int repaired_information = 0;
  int skipped_lines = 0;  // over every file (G2oReadOptions::skip_unknown_lines)
  // ReconcileSeparators' lines: separators one file lacked or whose copies differed.
  std::vector<std::string> warnings;
};

// Reads `dir/0.g2o` .. `dir/N-1.g2o` (N = how many consecutive files exist).
// Vertex keys must carry robot characters (graph/key.h) and file k must hold
// only robot k's vertices. Each separator should appear in both robots'
// files; where it does not, or the two copies differ, ReconcileSeparators
// settles it and says so in `warnings`.
StatusOr<MultiRobotGraph> ReadMultiRobotFolder(const std::string& dir,
                                               const G2oReadOptions& options = {});

// The centralised graph: all vertices, all inner constraints, each
// separator once.
StatusOr<PoseGraph> MergeSubgraphs(const MultiRobotGraph& team);

// ReadG2o for a file, ReadMultiRobotFolder + MergeSubgraphs for a folder.
StatusOr<G2oReadResult> ReadGraph(const std::string& file_or_dir, const G2oReadOptions& options = {});

}  // namespace cmap

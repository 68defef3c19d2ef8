// `cmap bench consensus` internals shared by the one-case command
// (bench_consensus.cpp) and its `--write-docs` suite (bench_consensus_docs.cpp).
// Internal to peers/cmap.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "common/status.h"
#include "consensus/agent.h"
#include "outliers/pcm.h"

namespace cmap::cli {

// One run of the distributed solver over the in-process bus. Every field is
// a command-line option of the same name (bench_consensus.cpp lists them).
struct BenchConsensusArgs {
  std::string input;  // a g2o file (split into `robots` blocks) or a multi-robot folder
  int robots = 0;
  std::string mode = "full";           // "dgs" | "full"
  std::string weights;                 // "unit" | "file"; empty: unit for dgs, file for full
  std::string information = "strict";  // "strict" | "repair"
  double rotation_tolerance = 1e-2;
  double pose_tolerance = 1e-2;
  double refine_decrease = 1e-7;
  double refine_step_m = 1e-3;
  double refine_gamma = 1.8;
  double gamma = 1.0;
  int init_sweeps = 20;
  int refine_iterations = 10;
  int max_sweeps = 1000;
  int coarse_interval = consensus::AgentOptions{}.coarse_interval;
  int coarse_chunk = consensus::AgentOptions{}.coarse_chunk_poses;
  int threads = 1;
  // Outlier rejection before the solve: "none" | "pcm" (outliers/team_pcm.h
  // on every robot pair's separators and every robot's loop closures, with
  // each robot's odometry from the input).
  std::string outliers = "none";
  double pcm_probability = ::cmap::outliers::PcmOptions{}.probability;
  // Stage 3's kernel on separators and loop closures (RobustLoss::Parse:
  // "none", "huber:B", "cauchy:C"), the centralised reference's too; the
  // gap is then in that objective (GraphRobustCost).
  std::string robust = "none";
  std::string out;  // non-empty: write the team's final estimate there (g2o)
};

// Runs the team and the centralised reference of the same graph and weights
// (in the team's gauge) and returns the figures as one JSON object (keys as
// `cmap bench consensus --json` prints them). With outliers == "pcm" the
// separators and loop closures PCM rejects are left out of both solves, and
// the object lists them (`rejected`: [from, to] as the input's vertex ids).
// Fails when the input cannot be read, the team cannot be formed, a solve
// fails or `out` cannot be written.
StatusOr<nlohmann::json> RunConsensusCase(const BenchConsensusArgs& args);

// The standard suite written into docs/BENCHMARKS.md's `bench-consensus`
// block: DGS on distributed-mapper's blocks_world beside its published
// figures, and full mode with 2, 5 and 10 robots on the pgo3d sets in
// `data_dir` (../shared/data by default). Prints progress on stderr.
// Returns the process exit code.
int WriteConsensusDocs(const std::string& data_dir, int threads);

}  // namespace cmap::cli

// cmap: the command-line tool (solve, eval, sim, map, report, replay, bench, swarm, ...).
// Robots run cmap-peer; this tool drives, evaluates and benchmarks them.
#include <CLI/CLI.hpp>

#include "common/heap.h"
#include "cmap/commands.h"

int main(int argc, char** argv) {
  cmap::KeepFreedMemoryInTheHeap();
  CLI::App app{"CMAP: decentralised collaborative mapping for robot teams"};
  app.require_subcommand(1);
  int exit_code = 0;

  cmap::cli::RegisterSolveCommand(app, exit_code);
  cmap::cli::RegisterEvalCommand(app, exit_code);
  cmap::cli::RegisterSimCommand(app, exit_code);
  cmap::cli::RegisterSwarmCommand(app, exit_code);
  cmap::cli::RegisterMapCommand(app, exit_code);
  cmap::cli::RegisterReportCommand(app, exit_code);
  cmap::cli::RegisterReplayCommand(app, exit_code);
  cmap::cli::RegisterKeysCommand(app, exit_code);

  CLI::App* bench = app.add_subcommand("bench", "Speed and accuracy benchmarks");
  bench->require_subcommand(1);
  cmap::cli::RegisterBenchSolveCommand(*bench, exit_code);
  cmap::cli::RegisterBenchConsensusCommand(*bench, exit_code);
  cmap::cli::RegisterBenchSimCommand(*bench, exit_code);
  cmap::cli::RegisterBenchMatchCommand(*bench, exit_code);
  cmap::cli::RegisterBenchSwarmCommand(*bench, exit_code);
  cmap::cli::RegisterBenchSecurityCommand(*bench, exit_code);
  cmap::cli::RegisterBenchImportCommand(*bench, exit_code);

  CLI::App* import = app.add_subcommand("import", "Import real recordings into a CMAP dataset");
  import->require_subcommand(1);
  cmap::cli::RegisterImportKittiCommand(*import, exit_code);
  cmap::cli::RegisterImportRosbagCommand(*import, exit_code);

  CLI11_PARSE(app, argc, argv);
  return exit_code;
}

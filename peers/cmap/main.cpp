// cmap: the command-line tool (solve, eval, bench, ...). Robots run cmap-peer.
#include <CLI/CLI.hpp>

#include "cmap/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"CMAP: decentralised collaborative mapping for robot teams"};
  app.require_subcommand(1);
  int exit_code = 0;
  cmap::cli::RegisterSolveCommand(app, exit_code);
  cmap::cli::RegisterEvalCommand(app, exit_code);
  cmap::cli::RegisterBenchCommand(app, exit_code);
  CLI11_PARSE(app, argc, argv);
  return exit_code;
}

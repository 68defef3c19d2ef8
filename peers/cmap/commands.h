// The `cmap` tool's subcommands. Each Register*Command adds one CLI11
// subcommand whose callback runs the command and stores its process exit code
// in `exit_code` (0 success, 1 runtime failure such as a bad file, 2 usage).
#pragma once

#include <CLI/CLI.hpp>

namespace cmap::cli {

void RegisterSolveCommand(CLI::App& app, int& exit_code);
void RegisterEvalCommand(CLI::App& app, int& exit_code);
void RegisterBenchCommand(CLI::App& app, int& exit_code);

}  // namespace cmap::cli

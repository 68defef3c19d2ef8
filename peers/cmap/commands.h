// The `cmap` tool's subcommands. Each Register* function adds one CLI11
// subcommand to `app` (or to the `bench` group) whose callback runs the
// command and stores the process exit code in `exit_code`: 0 success,
// 1 runtime failure (bad file, solver failure), 2 usage error.
#pragma once

#include <CLI/CLI.hpp>

namespace cmap::cli {

// Top-level commands, one source file each: <name>_command.cpp.
// (Declarations are added here as each command lands.)
void RegisterSolveCommand(CLI::App& app, int& exit_code);
void RegisterEvalCommand(CLI::App& app, int& exit_code);
void RegisterSimCommand(CLI::App& app, int& exit_code);
void RegisterSwarmCommand(CLI::App& app, int& exit_code);
void RegisterMapCommand(CLI::App& app, int& exit_code);
void RegisterReportCommand(CLI::App& app, int& exit_code);
void RegisterReplayCommand(CLI::App& app, int& exit_code);
void RegisterKeysCommand(CLI::App& app, int& exit_code);

// `cmap bench <name>` subcommands, one source file each: bench_<name>.cpp.
void RegisterBenchSolveCommand(CLI::App& bench, int& exit_code);
void RegisterBenchConsensusCommand(CLI::App& bench, int& exit_code);
void RegisterBenchSimCommand(CLI::App& bench, int& exit_code);
void RegisterBenchMatchCommand(CLI::App& bench, int& exit_code);
void RegisterBenchSwarmCommand(CLI::App& bench, int& exit_code);
void RegisterBenchSecurityCommand(CLI::App& bench, int& exit_code);
void RegisterBenchImportCommand(CLI::App& bench, int& exit_code);

// `cmap import <format>` subcommands, one source file each: import_<format>.cpp.
void RegisterImportKittiCommand(CLI::App& import, int& exit_code);
void RegisterImportRosbagCommand(CLI::App& import, int& exit_code);

}  // namespace cmap::cli

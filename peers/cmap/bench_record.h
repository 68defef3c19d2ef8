// Provenance of a generated benchmark table: the exact command that wrote it,
// the commit the binary was built from, the time, and the machine's load at
// the start and at the end of the run (seconds measured on a loaded machine
// are only as good as that load). Every `--write-docs` writer puts
// BenchFooter() under its tables, so a reader can rerun them.
#pragma once

#include <chrono>
#include <string>

namespace cmap::cli {

struct BenchStart {
  std::chrono::system_clock::time_point at;
  double load_1min = 0.0;  // getloadavg at the start; -1 when unreadable
};

// Reads the clock and the load average now.
BenchStart StartBench();

// This process's command line as typed, with the program shown as
// `build/bin/cmap` (where scripts and docs run it from).
std::string InvokedCommand();

// One paragraph: "Command: `...`. Built from commit C; <date>; load average
// (1 min) A at the start, B at the end, on N cores." Reads the load at the
// end when called.
std::string BenchFooter(const BenchStart& start);

}  // namespace cmap::cli

// Where the `cmap` tool finds the read-only shared data and the docs it
// updates, for commands that default to them.
#pragma once

#include <string>

namespace cmap::cli {

// $CMAP_SHARED_DATA if set, else the first existing of ./../shared/data and
// <repository>/../shared/data, the repository being two levels above the
// running binary (build/bin/cmap). Empty when none exists.
std::string SharedDataDir();

// <repository>/docs/BENCHMARKS.md, found the same way.
std::string BenchmarksDocPath();

// Replaces the text between `<!-- BEGIN name -->` and `<!-- END name -->` in
// the benchmarks document with `markdown` (appending the block, with its
// markers, when absent). Other sections are left byte-for-byte alone.
bool UpdateBenchmarksSection(const std::string& name, const std::string& markdown,
                             std::string* error);

}  // namespace cmap::cli

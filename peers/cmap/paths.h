// Where the `cmap` tool finds the read-only shared data and the docs it
// updates, for commands that default to them.
#pragma once

#include <string>

#include "common/status.h"

namespace cmap::cli {

// $CMAP_SHARED_DATA if set, else the first existing of ./../shared/data and
// <repository>/../shared/data, the repository being two levels above the
// running binary (build/bin/cmap). Empty when none exists.
std::string SharedDataDir();

// cmap-peer beside the running cmap binary (both land in build/bin), or
// "cmap-peer" (found on PATH) when the running binary cannot be located.
std::string DefaultPeerBinary();
// The running cmap binary itself, or "cmap" (found on PATH) when it cannot
// be located: what `cmap swarm --live` runs its replays with.
std::string SelfBinary();

// <repository>/docs/BENCHMARKS.md, found the same way.
std::string BenchmarksDocPath();

// Replaces the text between `<!-- BEGIN name -->` and `<!-- END name -->` in
// the benchmarks document with `markdown` (appending the block, with its
// markers, when absent). Other sections are left byte-for-byte alone.
bool UpdateBenchmarksSection(const std::string& name, const std::string& markdown,
                             std::string* error);

// An output directory a command may write into and later clear.
struct OutputDir {
  std::string path;
  // The directory itself is the command's: it did not exist, or it holds the
  // marker of an earlier run. False for an empty directory the user made.
  bool owned = false;
};

// Makes `dir` ready for a command's output, never deleting what the command
// did not write: a missing directory is created, an empty one used as it
// is, and one holding `marker` (a file name written by an earlier run of the
// same command) emptied. Writes `marker` into it. Fails with
// kFailedPrecondition, naming the directory and the marker, for a non-empty
// directory without the marker, and with kIoError on a file-system error.
StatusOr<OutputDir> PrepareOutputDir(const std::string& dir, const std::string& marker);

// Removes what PrepareOutputDir made the command's: the contents of `dir`,
// and the directory itself when owned. Refuses (kFailedPrecondition) when
// `marker` is no longer in it, as something else may have taken its place.
Status RemoveOutputDir(const OutputDir& dir, const std::string& marker);

// A new, empty directory under the system's temporary directory, named
// `prefix` plus a unique suffix, owned by the caller (for a default --out).
StatusOr<OutputDir> MakeTemporaryOutputDir(const std::string& prefix, const std::string& marker);

}  // namespace cmap::cli

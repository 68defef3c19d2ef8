// What the running `cmap` binary was built from, so a benchmark table can
// say which code produced it. Written at build time (cmake/WriteBuildInfo.cmake).
#pragma once

namespace cmap::cli {

// Abbreviated git commit of the source tree at build time, or "unknown"
// when the tree is not a git checkout.
const char* BuildCommit();

// True when tracked files differed from that commit at build time: the
// binary then holds changes no commit records.
bool BuildTreeHadChanges();

}  // namespace cmap::cli

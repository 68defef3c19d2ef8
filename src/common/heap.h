// Process-wide allocator setting for the programs (cmap, cmap-peer); not
// for libraries, which must not change their host's allocator.
#pragma once

namespace cmap {

// Every local pose-graph solve allocates and frees the same multi-megabyte
// Ceres and CHOLMOD workspaces; with glibc's defaults they go back to the
// kernel and are faulted in again at the next solve (230k page faults, a
// quarter of the wall time of the sphere2500 consensus benchmark,
// docs/BENCHMARKS.md). This keeps freed memory in the heap. Call once, at
// the start of main.
void KeepFreedMemoryInTheHeap();

}  // namespace cmap

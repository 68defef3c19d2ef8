// The clocks CMAP measures itself with, in seconds. Thread-safe.
#pragma once

namespace cmap {

// Monotonic wall time (std::chrono::steady_clock), from an arbitrary origin.
double SteadySeconds();
// CPU time of the calling thread (CLOCK_THREAD_CPUTIME_ID): the cost of a
// piece of work on one core, whatever else runs.
double ThreadCpuSeconds();
// CPU time of the whole process, every thread (CLOCK_PROCESS_CPUTIME_ID).
double ProcessCpuSeconds();

}  // namespace cmap

#!/usr/bin/env bash
# The test suite under sanitizers, in build trees of their own:
#   asan  every test, built with AddressSanitizer and UndefinedBehaviorSanitizer
#         (any UB report fails the test);
#   tsan  the consensus tests and the peers' thread-shared parts (LiveSet, NeighbourCaps),
#         built with ThreadSanitizer. The DDS tests are left out: in them TSan reports
#         string copies inside Fast DDS's own threads (WriterProxyData::copy against
#         DdsTransport::Open), which an uninstrumented library cannot be judged on.
# Usage: scripts/sanitize.sh [asan|tsan|all] (default all). Fast DDS 2.9 makes one
# known new/delete type-mismatch report inside the library, hence its ASAN_OPTIONS;
# Debian's Fast DDS is not built with TSan, so races inside it are suppressed
# (tests/sanitizers/tsan.supp), as are OpenMP's inside Ceres, and only CMAP's own code is judged.
set -euo pipefail
cd "$(dirname "$0")/.."
which="${1:-all}"
jobs="${CMAP_JOBS:-2}"

run_asan() {
  [[ -f build-asan/CMakeCache.txt ]] || cmake --preset asan >/dev/null
  cmake --build build-asan -j "$jobs"
  (cd build-asan &&
    ASAN_OPTIONS=new_delete_type_mismatch=0:detect_leaks=0 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --output-on-failure -j "$jobs" --timeout 1800)
}

run_tsan() {
  [[ -f build-tsan/CMakeCache.txt ]] || cmake --preset tsan >/dev/null
  # Also while building: gtest_discover_tests runs each binary to list its cases.
  export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tests/sanitizers/tsan.supp"
  cmake --build build-tsan -j "$jobs"
  (cd build-tsan &&
    ctest --output-on-failure -j "$jobs" --timeout 1800 -R '^(Agent|Coarse|LocalProblem|Ordering|TaskPool|Team|LiveSet|NeighbourCaps)\.')
}

case "$which" in
  asan) run_asan ;;
  tsan) run_tsan ;;
  all) run_asan; run_tsan ;;
  *) echo "usage: scripts/sanitize.sh [asan|tsan|all]" >&2; exit 2 ;;
esac

#!/usr/bin/env bash
# The test suite under sanitizers, in build trees of their own:
#   asan  every test, built with AddressSanitizer and UndefinedBehaviorSanitizer
#         (any UB report fails the test);
#   tsan  the consensus tests and the peers' thread-shared parts (LiveSet, NeighbourCaps),
#         built with ThreadSanitizer. The DDS tests are left out: in them TSan reports
#         string copies inside Fast DDS's own threads (WriterProxyData::copy against
#         DdsTransport::Open), which an uninstrumented library cannot be judged on.
#   ci    what .ci/run runs within its time budget: under ASan+UBSan, every test of the
#         code that takes outside input (geometry, graph, io, consensus, outliers, the DDS
#         conversions, transport, caps, security and state, and every parser's fuzz corpus),
#         leaving out the simulator, front end and commands, whose build alone doubles the
#         time; under TSan, the consensus tests.
# Usage: scripts/sanitize.sh [asan|tsan|ci|all] (default all). Fast DDS 2.9 makes one
# known new/delete type-mismatch report inside the library, hence its ASAN_OPTIONS;
# Debian's Fast DDS is not built with TSan, so races inside it are suppressed
# (tests/sanitizers/tsan.supp), as are OpenMP's inside Ceres, and only CMAP's own code is judged.
set -euo pipefail
cd "$(dirname "$0")/.."
which="${1:-all}"
jobs="${CMAP_JOBS:-2}"

export ASAN_OPTIONS="new_delete_type_mismatch=0:detect_leaks=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# Also while building: gtest_discover_tests runs each binary to list its cases.
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tests/sanitizers/tsan.supp"

# The ci subset's test executables. ctest lists the cases of every test target, built or
# not; those of targets left unbuilt show up as *_NOT_BUILT (and fuzz.* without their
# executable) and are excluded by name.
asan_ci_targets=(
  so3_test pose3_test
  key_test information_test covariance_test pose_graph_test chi2_test initialization_test
  pose_graph_solver_test se3_cost_test
  trajectory_io_test dataset_test dataset_pcd_test dataset_yaml_test g2o_io_test
  agent_test team_test coarse_test ordering_test local_problem_test
  chi2_quantile_test segments_test consistency_test max_clique_test pcm_test team_pcm_test
  separator_filter_test
  peers_conversions_test peers_checked_type_test peers_dds_transport_test peers_neighbour_caps_test
  peers_dds_security_test peers_live_set_test peers_map_conversions_test peers_map_topics_test
  peers_peer_state_test
  g2o_fuzz tum_fuzz kitti_poses_fuzz pcd_fuzz dataset_yaml_fuzz detections_fuzz state_fuzz
  swarm_scenario_fuzz dds_samples_fuzz
)
asan_ci_unbuilt='NOT_BUILT|^fuzz\.(peer_config|sim_scenario)$'
# Convergence runs on large graphs, 2-3 min each unoptimised under ASan: their code paths
# are those of the shorter Team cases, and the TSan run below takes them whole.
asan_ci_long='^Team\.(CoarseSweepsReachTheOptimumInFewerSweeps|GncTlsLeavesFalseSeparatorsNoPull|RemovingAFalseSeparatorFromBothEndsReachesTheCleanOptimum|DgsMatchesTheCentralisedTwoStageEstimateOnSixteenAndFortyNineRobots)$|^EvaluateCycle\.NoisyInliersFollowChiSquareSix$'
tsan_ci_targets=(agent_test team_test coarse_test ordering_test local_problem_test)
tsan_suites='^(Agent|Coarse|LocalProblem|Ordering|TaskPool|Team|LiveSet|NeighbourCaps)\.'

configure() {  # preset
  [[ -f "build-$1/CMakeCache.txt" ]] || cmake --preset "$1" >/dev/null
}

run_asan() {
  configure asan
  cmake --build build-asan -j "$jobs"
  (cd build-asan && ctest --output-on-failure -j "$jobs" --timeout 1800)
}

run_tsan() {
  configure tsan
  cmake --build build-tsan -j "$jobs"
  (cd build-tsan && ctest --output-on-failure -j "$jobs" --timeout 1800 -R "$tsan_suites")
}

run_ci() {
  configure asan
  cmake --build build-asan -j "$jobs" --target "${asan_ci_targets[@]}"
  (cd build-asan && ctest --output-on-failure --no-tests=error -j "$jobs" --timeout 900 -E "$asan_ci_unbuilt|$asan_ci_long")
  configure tsan
  cmake --build build-tsan -j "$jobs" --target "${tsan_ci_targets[@]}"
  (cd build-tsan && ctest --output-on-failure --no-tests=error -j "$jobs" --timeout 900 -R "$tsan_suites" -E 'NOT_BUILT')
}

case "$which" in
  asan) run_asan ;;
  tsan) run_tsan ;;
  ci) run_ci ;;
  all) run_asan; run_tsan ;;
  *) echo "usage: scripts/sanitize.sh [asan|tsan|ci|all]" >&2; exit 2 ;;
esac

#!/usr/bin/env bash
# Fuzzes every parser target in tests/fuzz with libFuzzer under AddressSanitizer and
# UndefinedBehaviorSanitizer (issue 18), FUZZ_SECONDS (default 60) per target, and prints per
# target: executions, coverage (cov: of libFuzzer's final line) and findings (crash, leak,
# timeout and out-of-memory inputs, kept in build-fuzz/findings/<target>/). A benchmark-style
# job: run it niced, by hand; CI replays the corpora through the gcc build instead
# (ctest -L fuzz).
#
#   FUZZ_SECONDS=60 nice -n 10 scripts/fuzz.sh [target ...]     (default: every target)
#
# Environment: FUZZ_BUILD_DIR (build-fuzz), FUZZ_JOBS (build jobs, 1), CMAP_BIN (a cmap
# binary whose `cmap sim` output seeds the corpora; default build/bin/cmap, skipped when
# absent), CMAP_SHARED_DATA (../shared/data: small g2o and PCD files seed the corpora).
# Corpora grow in build-fuzz/corpus/<target>/ (outside git); a finding is copied by hand into
# tests/fuzz/regressions/<target>/ with its fix. Exits 1 when any target had a finding.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
SECONDS_PER_TARGET=${FUZZ_SECONDS:-60}
BUILD=${FUZZ_BUILD_DIR:-build-fuzz}
JOBS=${FUZZ_JOBS:-1}
CMAP_BIN=${CMAP_BIN:-build/bin/cmap}
SHARED=${CMAP_SHARED_DATA:-$ROOT/../shared/data}
ALL_TARGETS=(g2o tum kitti_poses pcd dataset_yaml detections state swarm_scenario sim_scenario peer_config dds_samples)
TARGETS=("$@")
((${#TARGETS[@]} > 0)) || TARGETS=("${ALL_TARGETS[@]}")

if ! command -v clang++ >/dev/null 2>&1; then
  echo "fuzz.sh: installing clang (libFuzzer comes with it)"
  SUDO=""; [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends clang
fi

mkdir -p "$BUILD"
SAN="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_C_FLAGS="-fsanitize=fuzzer-no-link $SAN" -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link $SAN" \
  -DCMAKE_EXE_LINKER_FLAGS="$SAN" -DCMAP_LIBFUZZER=ON -DCMAP_BUILD_BENCHMARKS=OFF >"$BUILD/configure.log" 2>&1 ||
  { tail -20 "$BUILD/configure.log"; exit 1; }
cmake --build "$BUILD" -j"$JOBS" --target "${TARGETS[@]/%/_fuzz}" >"$BUILD/build.log" 2>&1 ||
  { grep -E "error" "$BUILD/build.log" | head -20; exit 1; }

# The simulator's output, once per build dir: a 1 s lunar_x run (two robots, eleven scans each).
SIM="$BUILD/sim_seed"
if [[ ! -f "$SIM/dataset.yaml" && -x "$CMAP_BIN" ]]; then
  "$CMAP_BIN" sim --scenario configs/scenarios/lunar_x.yaml --out "$SIM" --duration 1 --threads 1 >/dev/null 2>&1 ||
    echo "fuzz.sh: cmap sim failed; corpora are seeded without it"
fi
[[ -f "$SIM/dataset.yaml" ]] || echo "fuzz.sh: no simulator seeds ($CMAP_BIN missing)"

# Copies the seeds of one target into its working corpus: the committed seeds and regression
# inputs, the checkout's configs, small files of the shared data and the simulator's output.
seed() {
  local target=$1 dir=$2
  mkdir -p "$dir"
  for d in "tests/fuzz/corpus/$target" "tests/fuzz/regressions/$target"; do
    [[ -d $d ]] && cp -n "$d"/* "$dir"/ 2>/dev/null || true
  done
  local -a extra=()
  set +o pipefail  # find | head: head may close the pipe first
  case $target in
    g2o) extra=($(find "$SHARED" -name '*.g2o' -size -20k 2>/dev/null | head -20)) ;;
    pcd) extra=($(find "$SHARED" -name '*.pcd' -size -40k 2>/dev/null | head -20)) ;;
    tum) extra=($(find "$SIM" -name '*.tum' 2>/dev/null)) ;;
    dataset_yaml) extra=($(find "$SIM" -maxdepth 1 -name dataset.yaml 2>/dev/null)) ;;
    detections) extra=($(find "$SIM" -name detections.csv 2>/dev/null)) ;;
    swarm_scenario | sim_scenario) extra=(configs/scenarios/*.yaml) ;;
    peer_config) extra=(configs/peers/*.yaml) ;;
  esac
  set -o pipefail
  local i=0
  for f in "${extra[@]}"; do cp "$f" "$dir/seed_$((i++))_$(basename "$f")"; done
}

printf '\n%-16s %12s %8s %9s\n' target executions cov findings
status=0
for target in "${TARGETS[@]}"; do
  corpus="$BUILD/corpus/$target" findings="$BUILD/findings/$target" log="$BUILD/logs/$target.log"
  seed "$target" "$corpus"
  mkdir -p "$findings" "$(dirname "$log")"
  set +e
  ASAN_OPTIONS=new_delete_type_mismatch=0 "$BUILD/fuzz/${target}_fuzz" -max_total_time="$SECONDS_PER_TARGET" \
    -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 -artifact_prefix="$findings/" \
    "$corpus" >"$log" 2>&1
  set -e
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*')
  found=$(find "$findings" -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l)
  printf '%-16s %12s %8s %9s\n' "$target" "${execs:-?}" "${cov:-?}" "$found"
  ((found == 0)) || status=1
done
echo "logs: $BUILD/logs/, findings: $BUILD/findings/"
exit $status

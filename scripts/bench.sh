#!/usr/bin/env bash
# Regenerates the generated blocks of docs/BENCHMARKS.md on the current binary,
# one writer after the other, and prints how long each took. With block names
# as arguments (bench-sim bench-solve bench-consensus bench-match bench-dds
# team-run bench-live) it runs only those. A benchmark, not a test: CI does not run it.
# About 40 minutes on 2 cores, most of it simulating and running lunar_team on
# three seeds; the datasets stay under out/bench/ and later runs reuse them.
# Each writer's output is logged to out/bench/logs/<block>.log.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p out/bench/logs
scripts/build.sh >out/bench/logs/build.log 2>&1 || { echo "bench.sh: build failed (out/bench/logs/build.log)" >&2; exit 1; }

declare -A command=(
  [bench-sim]="build/bin/cmap bench sim --scenario configs/scenarios/lunar_team.yaml --threads 2 --write-docs"
  [bench-solve]="build/bin/cmap bench solve --threads 2 --write-docs"
  [bench-consensus]="build/bin/cmap bench consensus --threads 2 --write-docs"
  [bench-match]="build/bin/cmap bench match --accuracy --write-docs"
  [bench-dds]="build/bin/cmap bench swarm --part dds --work out/bench --write-docs"
  [team-run]="build/bin/cmap bench swarm --part team --seeds 11,12,13 --work out/bench --write-docs"
  [bench-live]="build/bin/cmap bench swarm --part live --seeds 11 --live-rate 10 --work out/bench --write-docs"
)
order=(bench-sim bench-solve bench-consensus bench-match bench-dds team-run bench-live)
blocks=("$@")
((${#blocks[@]})) || blocks=("${order[@]}")

failed=0
for block in "${blocks[@]}"; do
  if [[ -z "${command[$block]:-}" ]]; then
    echo "bench.sh: unknown block '$block' (known: ${order[*]})" >&2
    exit 2
  fi
  echo "== $block: ${command[$block]}"
  start=$SECONDS
  if ${command[$block]} >"out/bench/logs/$block.log" 2>&1; then
    echo "== $block: $((SECONDS - start)) s"
  else
    echo "== $block: FAILED after $((SECONDS - start)) s (out/bench/logs/$block.log)"
    failed=1
  fi
done
exit $failed

#!/usr/bin/env bash
# Installs what is missing, builds, and runs CMAP's main job on its embedded
# default. Until the team run lands, that is the centralised solver on the
# real parking-garage pose graph from ../shared/data.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
scripts/build.sh
data="${CMAP_SHARED_DATA:-$(cd .. && pwd)/shared/data}"
input="${1:-$data/pgo3d_benchmarks/parking-garage.g2o}"
mkdir -p out
echo
echo "== cmap solve $(basename "$input") (chordal initialisation, Levenberg-Marquardt) =="
build/bin/cmap solve "$input" --init chordal --threads 2 --out out/solved.g2o
echo
echo "optimised graph written to out/solved.g2o"

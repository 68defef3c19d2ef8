#!/usr/bin/env bash
# Configures (once) and builds the release preset into build/.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ ! -f build/CMakeCache.txt ]]; then
  cmake --preset release >/dev/null
fi
# Two jobs: one PCL-heavy translation unit needs about 1.1 GB and the CI machine has 2 cores.
cmake --build build -j "${CMAP_JOBS:-2}"

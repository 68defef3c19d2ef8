#!/usr/bin/env bash
# Installs what is missing, builds, and runs CMAP's main job on its embedded
# default: the lunar_team scenario. It simulates the three rovers once (into
# out/lunar_team/dataset, reused on later runs), then runs one cmap-peer per
# rover over DDS on loopback with `cmap swarm`: each peer runs its front end
# over its own recording (add --rate 10 to the cmap swarm line below to play
# the recordings back online instead), the team optimises, and the table shows per robot
# the distance driven, odometry drift and ATE, the ATE after optimisation,
# the separators it found and the bytes it sent; under it, the team map's
# figures (elevation RMSE at ground-truth, odometry and optimised poses, the
# reference box's size error at odometry and optimised poses). Outputs land in
# out/; it ends with `cmap report`, whose page
# (out/<name>/swarm/report/index.html) shows it all.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
scripts/build.sh
scenario="${1:-configs/scenarios/lunar_team.yaml}"
name="$(basename "$scenario" .yaml)"
dataset="out/$name/dataset"
if [[ ! -f "$dataset/dataset.yaml" ]]; then
  echo
  echo "== cmap sim $name (about 3 minutes on 2 cores; once) =="
  rm -rf "$dataset"
  build/bin/cmap sim --scenario "$scenario" --out "$dataset" --threads 2
fi
echo
echo "== cmap swarm $name: one cmap-peer per robot over DDS (loopback) =="
status=0
build/bin/cmap swarm --scenario "$scenario" --data "$dataset" --out "out/$name/swarm" || status=$?
echo
echo "per-peer logs, estimates (TUM, g2o) and status: out/$name/swarm/<robot>/"
echo "each peer's own team map (built over DDS): out/$name/swarm/<robot>/map/"
echo "the scored team map: out/$name/swarm/map/ (cloud.ply, cloud.pcd, elevation.tif, elevation.png, elevation_odometry.tif)"
echo
echo "== cmap report: the page to open =="
# The report is written even when the team missed its convergence rule: it
# shows each peer's final estimate either way.
report_status=0
build/bin/cmap report --run "out/$name/swarm" --data "$dataset" || report_status=$?
if [[ $status -ne 0 ]]; then
  # The team converges on lunar_team (docs/BENCHMARKS.md, "Team run"); when it
  # does not (a loaded machine past the scenario's timeout, a peer that
  # failed), the table above is still each peer's final estimate.
  echo "cmap swarm exited with status $status: the team did not meet its own convergence rule (see docs/BENCHMARKS.md, Team run)"
fi
if [[ $report_status -ne 0 ]]; then
  echo "cmap report exited with status $report_status"
  [[ $status -ne 0 ]] || status=$report_status
fi
exit $status

#!/usr/bin/env bash
# Installs exactly the Debian 12 packages CMAP needs, and only when one is missing,
# so a second run costs a dpkg query and nothing else; and the npm packages of
# the report's browser test (tests/report) and of the ROS 2 wire test (tests/ros2),
# when they are not there yet.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config ccache
  libeigen3-dev libceres-dev libsuitesparse-dev
  libpcl-dev
  libfastrtps-dev fastddsgen
  libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libgdal-dev
  # cmap import rosbag: Debian's own ROS 1 bag reader and the message types it
  # converts (PointCloud2, Odometry, PoseStamped, /tf_static's TFMessage).
  librosbag-storage-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev
  libtf2-msgs-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  iproute2 nftables procps
  # DDS Security keystores (cmap keys): libcrypto, and the openssl tool the
  # keystore test checks them with.
  libssl-dev openssl
  # cmap report: gnuplot draws the plots (SVG), three.js the 3-D view; its
  # browser test drives Debian's Chromium through playwright-core from npm.
  gnuplot-nox libjs-three
  chromium nodejs
)

missing=()
for p in "${PACKAGES[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

# Some nodejs builds (NodeSource's) carry npm themselves and conflict with
# Debian's npm package: ask for it only when there is no npm at all.
command -v npm >/dev/null 2>&1 || missing+=(npm)

if ((${#missing[@]} > 0)); then
  echo "deps.sh: installing ${missing[*]}"
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The report's browser test drives Chromium with playwright-core, pinned by
# tests/report/package-lock.json; node_modules stays out of git.
report_tests="$(dirname "$0")/../tests/report"
if [[ ! -f "$report_tests/node_modules/playwright-core/package.json" ]]; then
  echo "deps.sh: npm ci in tests/report (playwright-core)"
  (cd "$report_tests" && npm ci --no-audit --no-fund --loglevel=error)
fi

# The ROS 2 wire test decodes CMAP's bytes with Foxglove's CDR serialiser and the official
# ROS 2 message definitions, pinned by tests/ros2/package-lock.json.
ros2_tests="$(dirname "$0")/../tests/ros2"
if [[ ! -f "$ros2_tests/node_modules/@foxglove/rosmsg2-serialization/package.json" ||
      ! -f "$ros2_tests/node_modules/@foxglove/rosmsg-msgs-common/package.json" ]]; then
  echo "deps.sh: npm ci in tests/ros2 (@foxglove/rosmsg2-serialization, rosmsg-msgs-common)"
  (cd "$ros2_tests" && npm ci --no-audit --no-fund --loglevel=error)
fi

#!/usr/bin/env bash
# Installs the Debian 12 packages the toolkit needs, then configures and builds it (Release, -j2).
#   scripts/setup.sh [BUILD_DIR]      (default: build)
# Extra CMake arguments can be passed in SQ_CMAKE_ARGS, e.g. SQ_CMAKE_ARGS=-DSQ_SANITIZE=ON.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}

packages=(
  build-essential cmake pkg-config make
  libeigen3-dev libpcl-dev coinor-libipopt-dev libceres-dev libyaml-cpp-dev nlohmann-json3-dev
  libopencv-dev libstb-dev liblz4-dev liblzf-dev liblapack-dev libgtest-dev libgmock-dev libbenchmark-dev libmujoco-dev
  python3   # scripts/results.sh and scripts/function_lengths.py (the FunctionLengths test)
  parallel  # sq-eval batch runs over local workers or ssh hosts (scripts/Makefile, docs/sq-eval.md)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  echo "setup: installing ${missing[*]}"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release ${SQ_CMAKE_ARGS:-}
cmake --build "$build" -j2
echo "setup: built into $build"

#!/usr/bin/env bash
# Installs the Debian 12 packages the project needs (when missing), then configures
# and builds. Usage: scripts/setup.sh [BUILD_DIR] [extra cmake args...]
# Installing needs root (apt-get); everything else runs as any user.
set -euo pipefail
case "${1:-}" in -h | --help) sed -n "2,/^set -euo/{/^#/s/^# \{0,1\}//p}" "$0"; exit 0 ;; esac
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
shift || true

packages=(g++ cmake make pkg-config ccache
  coinor-libipopt-dev liblapack-dev libblas-dev libgfortran-12-dev libnlopt-cxx-dev libeigen3-dev libcgal-dev libgmp-dev libmpfr-dev
  nlohmann-json3-dev catch2 libcli11-dev libboost-dev
  python3 python3-dev python3-jsonschema python3-pytest pybind11-dev python3-pybind11
  mosquitto libmosquitto-dev librsvg2-bin
  clang-14 libfuzzer-14-dev libclang-rt-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: missing packages and not root; run as root or: sudo apt-get install ${missing[*]}" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build" -j"$(nproc)"

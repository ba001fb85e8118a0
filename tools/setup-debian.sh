#!/usr/bin/env bash
# Installs what velopose needs to build and test from Debian 12's packages. Run as root; does
# nothing when everything is there already. Used by tools/run.sh and tools/test.sh.
set -euo pipefail

packages=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev libopencv-core-dev libopencv-imgproc-dev   # estimator
  libembree-dev libtbb-dev                                 # sensor model (Embree 3)
  sumo                                                     # traffic (libsumo, netconvert)
  libcli11-dev nlohmann-json3-dev libyaml-cpp-dev          # command line, formats
  libosmesa6-dev libopencv-imgcodecs-dev                   # velopose render (OSMesa, PNG)
  gnuplot-nox                                              # evaluate's plots
  libgtest-dev libgmock-dev libbenchmark-dev               # tests, benchmarks
  clang libclang-rt-14-dev                                 # sanitizer build, libFuzzer targets
  python3                                                  # the exec: protocol's example
  python3-dev pybind11-dev python3-numpy python3-pytest    # the Python module velopose, its tests
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "velopose setup: missing packages: ${missing[*]}; run as root or install them with apt-get" >&2
  exit 1
fi
echo "velopose setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null

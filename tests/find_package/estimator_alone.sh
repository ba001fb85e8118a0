#!/usr/bin/env bash
# ctest estimator_alone_builds_and_installs: configure and build velopose from SOURCE_DIR with
# -DVELOPOSE_BUILD_SIM=OFF -DVELOPOSE_BUILD_TOOLS=OFF (what a user of the estimator alone does),
# check that the configuration looked for none of the simulator's dependencies, then install it
# and build and run the user project of this folder against it (run.sh estimator).
#   estimator_alone.sh SOURCE_DIR [COMPILER [FLAGS [LAUNCHER]]]
set -euo pipefail
source_dir=$1 compiler=${2:-c++} flags=${3:-} launcher=${4:-}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d /tmp/velopose_estimator_alone.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cmake -S "$source_dir" -B "$tmp/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DVELOPOSE_BUILD_SIM=OFF \
  -DVELOPOSE_BUILD_TOOLS=OFF -DBUILD_TESTING=OFF -DCMAKE_CXX_COMPILER="$compiler" "-DCMAKE_CXX_FLAGS=$flags" \
  ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher"} > "$tmp/configure.log" \
  || { cat "$tmp/configure.log"; exit 1; }
if grep -i -E '^(embree|TBB|Sumo|CLI11|nlohmann_json|yaml-cpp|PkgConfig|OSMesa)[_A-Za-z]*(:|=)' "$tmp/build/CMakeCache.txt"; then
  echo "the estimator-only configuration looked for a dependency of the simulator or the tools"; exit 1
fi
cmake --build "$tmp/build" > "$tmp/build.log" || { cat "$tmp/build.log"; exit 1; }
"$here/run.sh" "$tmp/build" "$compiler" "$flags" estimator

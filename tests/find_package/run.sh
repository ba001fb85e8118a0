#!/usr/bin/env bash
# ctest find_package_user_method: install velopose from BUILD_DIR into a temporary prefix, build the
# user project of this folder against it with find_package(velopose), and run it.
#   run.sh BUILD_DIR [COMPILER [FLAGS [PARTS]]]
# PARTS: estimator-and-cli (the default: the plugin runs in the installed command line as well) or
# estimator (a build with -DVELOPOSE_BUILD_SIM=OFF -DVELOPOSE_BUILD_TOOLS=OFF: no command line).
set -euo pipefail
build_dir=$1 compiler=${2:-c++} flags=${3:-} parts=${4:-estimator-and-cli}
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d /tmp/velopose_find_package.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build_dir" --prefix "$tmp/prefix" > "$tmp/install.log"
# The package exports the estimator and nothing of our build: no warning flags for its users.
if grep -l -e 'velopose_warnings' -e 'velopose::warnings' -e '-Wshadow' "$tmp"/prefix/lib*/cmake/velopose/*.cmake; then
  echo "the installed package carries velopose's warning flags"; exit 1
fi
cmake -S "$here" -B "$tmp/build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_CXX_COMPILER="$compiler" "-DCMAKE_CXX_FLAGS=$flags" > "$tmp/configure.log" \
  || { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/build" > "$tmp/build.log" || { cat "$tmp/build.log"; exit 1; }
"$tmp/build/user_method"
case "$parts" in
  estimator)
    if [ -e "$tmp/prefix/bin/velopose" ]; then echo "an estimator-only build installed the command line"; exit 1; fi
    if [ -e "$tmp/build/user_testbed" ]; then echo "an estimator-only build installed velopose::testbed"; exit 1; fi
    exit 0 ;;
  estimator-and-cli) ;;
  *) echo "run.sh: PARTS must be estimator or estimator-and-cli, got '$parts'"; exit 2 ;;
esac
# The testbed from the user's own program: a scenario's frames and the closed loop.
"$tmp/build/user_testbed" "$here/../../scenarios/crowded-crossroads"
# The plugin, through the installed command line, on a cluster of the repository's examples.
out=$("$tmp/prefix/bin/velopose" --plugin "$tmp/build/libuser_plugin.so" estimate \
  "$here/../../tools/examples/clusters/car_corner_15m.pcd" --method box-centre)
echo "$out"
case "$out" in
  *'"method":"box-centre"'*'"status":"ok"'*) ;;
  *) echo "the plugin's method did not run"; exit 1 ;;
esac

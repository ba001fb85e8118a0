#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite with ctest, twice:
#  1. the Release build (build/), as users run it;
#  2. the same suite built by clang with AddressSanitizer and UndefinedBehaviorSanitizer
#     (build-asan/; any report fails the test it happens in), plus the libFuzzer targets of every
#     reader and of the exec: answer parser, each for VELOPOSE_FUZZ_SECONDS (20) from its seed
#     corpus (tests/fuzz/). Without the Python module: an ASan extension cannot load into a plain python.
# `tools/test.sh --quick` runs only the first.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup-debian.sh
bash tools/build.sh
echo "== ctest (Release)"
ctest --test-dir build --output-on-failure -j"$(nproc)"
if [ "${1:-}" = "--quick" ]; then
  exit 0
fi
echo "== build-asan: clang, -fsanitize=address,undefined, fuzzers"
CC=clang CXX=clang++ cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DVELOPOSE_BUILD_BENCHMARKS=OFF -DVELOPOSE_BUILD_FUZZERS=ON \
  -DVELOPOSE_BUILD_PYTHON=OFF \
  -DVELOPOSE_FUZZ_SECONDS="${VELOPOSE_FUZZ_SECONDS:-20}" \
  "-DCMAKE_CXX_FLAGS=-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined -fno-omit-frame-pointer" \
  >/dev/null
cmake --build build-asan -j"$(nproc)"
echo "== ctest (AddressSanitizer + UndefinedBehaviorSanitizer, fuzzers)"
export ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:check_initialization_order=1
export LSAN_OPTIONS=suppressions=$PWD/tools/sanitizers/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build-asan --output-on-failure -j"$(nproc)"

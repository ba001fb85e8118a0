# A user's regression gate on velopose, as its own ctest project (docs/usage.md, "Gating on a
# baseline"). Your estimator runs as an exec: program (here velopose's Python example) beside the
# paper's method; the run is compared with the summary you committed, and the test fails (exit
# 3) when a metric got worse than tolerance.yaml allows.
#
#   cmake -S tools/examples/regression_gate -B build-gate -DVELOPOSE=$PWD/build/tools/velopose \
#         -DVELOPOSE_SCENARIOS=$PWD/scenarios
#   ctest --test-dir build-gate --output-on-failure
#
# To accept a change on purpose: copy build-gate/run/summary.json over baseline/summary.json.
cmake_minimum_required(VERSION 3.22)
project(pose_regression_gate NONE)
enable_testing()
set(VELOPOSE velopose CACHE FILEPATH "The velopose binary")
set(VELOPOSE_SCENARIOS "" CACHE PATH "velopose's scenarios/ folder")
if(NOT EXISTS "${VELOPOSE_SCENARIOS}/crossroads/scenario.yaml")
  message(FATAL_ERROR "VELOPOSE_SCENARIOS must be velopose's scenarios/ folder (got '${VELOPOSE_SCENARIOS}')")
endif()
# Run from this folder, so the exec: method's name (its path as given) is the same on every machine.
add_test(NAME pose_regression
         COMMAND ${VELOPOSE} evaluate ${VELOPOSE_SCENARIOS}/crossroads --frames 100
                 --methods lfm,exec:../pca_estimator.py
                 --out ${CMAKE_CURRENT_BINARY_DIR}/run --overwrite
                 --baseline baseline/summary.json --tolerance tolerance.yaml
         WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})

find_package(GTest REQUIRED)

# Synthetic clusters: an analytic ray-cast of boxes by an HDL-64E-like fan, for tests and benchmarks.
add_library(velopose_test_support STATIC support/synthetic_cluster.cpp)
target_include_directories(velopose_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(velopose_test_support PUBLIC velopose::estimator PRIVATE velopose_warnings)

if(VELOPOSE_BUILD_TOOLS)
  find_package(TBB REQUIRED)
  # Regenerates tools/examples/clusters/ (test_cli checks the committed files match it).
  add_executable(velopose-make-example-clusters support/make_example_clusters.cpp)
  target_link_libraries(velopose-make-example-clusters PRIVATE velopose_test_support velopose::io
                        nlohmann_json::nlohmann_json velopose_warnings)

  # The estimator over the tests' synthetic grid, per parameter file (docs/estimator.md).
  add_executable(velopose-synthetic-accuracy support/synthetic_accuracy.cpp)
  target_link_libraries(velopose-synthetic-accuracy PRIVATE velopose_test_support velopose::io velopose_warnings)
endif()

# velopose_test(name [libs...]): tests/test_<name>.cpp as one gtest binary, registered with ctest.
function(velopose_test name)
  add_executable(test_${name} test_${name}.cpp)
  target_link_libraries(test_${name} PRIVATE GTest::gtest_main velopose_test_support velopose_warnings ${ARGN})
  target_compile_definitions(test_${name} PRIVATE
    VELOPOSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    VELOPOSE_BUILD_DIR="${PROJECT_BINARY_DIR}")
  if(VELOPOSE_BUILD_TOOLS)
    target_compile_definitions(test_${name} PRIVATE
      VELOPOSE_BINARY="$<TARGET_FILE:velopose>"
      VELOPOSE_MAKE_EXAMPLES="$<TARGET_FILE:velopose-make-example-clusters>")
  endif()
  gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

include(GoogleTest)
# The estimator's own tests: velopose::estimator alone.
velopose_test(likelihood_field_model)
velopose_test(rng)
velopose_test(scaling_series)
velopose_test(lfm_estimator)
velopose_test(lshape_estimator)
velopose_test(estimators)
velopose_test(see_through)
velopose_test(size_classes)
velopose_test(tracker)

if(VELOPOSE_BUILD_SIM)
  velopose_test(sumo_traffic velopose::sim)
  add_dependencies(test_sumo_traffic scenario_nets)
  velopose_test(trajectory velopose::sim)
endif()

# The simulator, the formats, the evaluation and the command line.
if(VELOPOSE_BUILD_TOOLS)
  velopose_test(rivals_kitti velopose::io)
  velopose_test(point_cloud velopose::io)
  velopose_test(kitti_object velopose::io)
  velopose_test(estimator_params_yaml velopose::io)
  velopose_test(hdl64e_scanner velopose::sim velopose::io)
  velopose_test(body velopose::sim velopose::io)
  velopose_test(front_check velopose::sim velopose::io velopose::estimator)
  # The scanner's lane forms against each other and the return model: sim's private headers.
  velopose_test(lane_forms velopose::sim velopose::io)
  target_include_directories(test_lane_forms PRIVATE ${PROJECT_SOURCE_DIR}/sim/src)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(test_lane_forms PRIVATE -ffp-contract=off)  # as velopose_sim's
  endif()
  velopose_test(return_model velopose::sim velopose::io nlohmann_json::nlohmann_json)
  add_dependencies(test_return_model velopose)
  velopose_test(scan_io velopose::io)
  velopose_test(simulate velopose::io velopose::sim)
  target_compile_definitions(test_simulate PRIVATE VELOPOSE_CALIBRATION_FROM_BINDIR="${VELOPOSE_CALIBRATION_FROM_BINDIR}")
  add_dependencies(test_simulate velopose)
  velopose_test(cli velopose::io nlohmann_json::nlohmann_json)
  velopose_test(eval velopose::eval velopose::style TBB::tbb)
  velopose_test(ego_motion velopose::eval velopose::io)
  velopose_test(twin velopose::eval velopose::style nlohmann_json::nlohmann_json)
  velopose_test(evaluate velopose::testbed nlohmann_json::nlohmann_json)
  velopose_test(testbed velopose::testbed velopose::io nlohmann_json::nlohmann_json)
  add_dependencies(test_evaluate velopose)
  velopose_test(interrupt nlohmann_json::nlohmann_json)
  add_dependencies(test_interrupt velopose)
  velopose_test(errors nlohmann_json::nlohmann_json)
  add_dependencies(test_errors velopose)
  add_dependencies(test_cli velopose velopose-make-example-clusters)
  if(VELOPOSE_BUILD_RENDER)  # OSMesa pictures; the CLI tests run the binary
    velopose_test(render velopose::render velopose::testbed_render velopose::io OpenCV::imgcodecs nlohmann_json::nlohmann_json)
    add_dependencies(test_render velopose)
  endif()
endif()

# The benchmark binaries, and a test that each runs (timings are read from them by hand:
# docs/results.md).
if(VELOPOSE_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(benchmarks)
  else()
    message(STATUS "Google Benchmark not found (Debian: libbenchmark-dev): the benchmarks are not built")
  endif()
endif()

# find_package(velopose) from a user's out-of-tree project: install, build against it, run a
# user-defined, registered method (and, with the command line, the same method as its plugin).
# The user's project is built with this build's compiler and flags (sanitizers included).
if(VELOPOSE_BUILD_TOOLS)
  set(VELOPOSE_INSTALLED_PARTS estimator-and-cli)
else()
  set(VELOPOSE_INSTALLED_PARTS estimator)
endif()
add_test(NAME find_package_user_method COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/find_package/run.sh ${PROJECT_BINARY_DIR}
                                               ${CMAKE_CXX_COMPILER} "${CMAKE_CXX_FLAGS}" ${VELOPOSE_INSTALLED_PARTS})
set_tests_properties(find_package_user_method PROPERTIES TIMEOUT 300)
if(VELOPOSE_BUILD_SIM OR VELOPOSE_BUILD_TOOLS)
  # The same for the estimator alone, built afresh without the simulator and the tools.
  add_test(NAME estimator_alone_builds_and_installs
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/find_package/estimator_alone.sh ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CXX_COMPILER} "${CMAKE_CXX_FLAGS}" "${CMAKE_CXX_COMPILER_LAUNCHER}")
  set_tests_properties(estimator_alone_builds_and_installs PROPERTIES TIMEOUT 900)
endif()

if(VELOPOSE_BUILD_TOOLS)
  # The regression-gate example a user copies (tools/examples/regression_gate/), run as its own
  # ctest project against this build. Its baseline was made by the Release build: a sanitizer or
  # other compiler build may differ in the last digits, so it runs in plain builds only.
  # Its nested project is configured with this build's generator and make program: a minimal Debian
  # root has ninja-build (tools/setup-debian.sh) and no make. example_regression_gate_configures_without_path
  # configures it with an empty PATH, so a tool looked up by name (make, for the default generator)
  # fails it.
  set(VELOPOSE_GATE_CONFIGURE "'${CMAKE_COMMAND}' -G '${CMAKE_GENERATOR}' -DCMAKE_MAKE_PROGRAM='${CMAKE_MAKE_PROGRAM}' -S '${PROJECT_SOURCE_DIR}/tools/examples/regression_gate' -DVELOPOSE='$<TARGET_FILE:velopose>' -DVELOPOSE_SCENARIOS='${PROJECT_SOURCE_DIR}/scenarios'")
  add_test(NAME example_regression_gate_configures_without_path
           COMMAND sh -c "rm -rf '${CMAKE_CURRENT_BINARY_DIR}/regression_gate_nopath' && PATH=/nonexistent ${VELOPOSE_GATE_CONFIGURE} -B '${CMAKE_CURRENT_BINARY_DIR}/regression_gate_nopath' > /dev/null")
  if(NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
    add_test(NAME example_regression_gate
             COMMAND sh -c "${VELOPOSE_GATE_CONFIGURE} -B '${CMAKE_CURRENT_BINARY_DIR}/regression_gate' > /dev/null && '${CMAKE_CTEST_COMMAND}' --test-dir '${CMAKE_CURRENT_BINARY_DIR}/regression_gate' --output-on-failure")
    set_tests_properties(example_regression_gate PROPERTIES TIMEOUT 300)
  endif()
endif()

if(VELOPOSE_PYTHON)
  # The Python package (tools/python/) with pytest, against the command line it must agree with: one ctest test per
  # file (python_estimate, python_testbed), so they run side by side.
  set(VELOPOSE_PYTHON_TEST_ENV PYTHONPATH=${VELOPOSE_PYTHON_DIR} PYTHONDONTWRITEBYTECODE=1
      VELOPOSE_CLI=$<TARGET_FILE:velopose> VELOPOSE_SCENARIOS=${PROJECT_SOURCE_DIR}/scenarios)
  foreach(part estimate testbed)
    add_test(NAME python_${part}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider test_${part}.py
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python_${part} PROPERTIES ENVIRONMENT "${VELOPOSE_PYTHON_TEST_ENV}" TIMEOUT 600)
  endforeach()
endif()

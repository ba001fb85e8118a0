# libFuzzer targets (clang; configure with CC=clang CXX=clang++ and -fsanitize=fuzzer-no-link in
# the flags so the readers are instrumented: tools/test.sh does). Each runs for a bounded time in
# ctest from its seed corpus in tests/fuzz/corpus/TARGET/; inputs that found bugs stay there as
# regression inputs.
set(VELOPOSE_FUZZ_SECONDS 20 CACHE STRING "Seconds each fuzz target runs in ctest")
foreach(target pcd kitti_bin kitti_label kitti_tracking_label kitti_calib calibration_yaml scenario_yaml labels_json
               estimator_params_yaml sumo_polygons exec_answer)
  add_executable(fuzz_${target} fuzz_readers.cpp)
  target_compile_definitions(fuzz_${target} PRIVATE VELOPOSE_FUZZ_TARGET="${target}")
  target_link_libraries(fuzz_${target} PRIVATE velopose::io velopose::eval nlohmann_json::nlohmann_json)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  add_test(NAME fuzz_${target}
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:fuzz_${target}>
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target} ${VELOPOSE_FUZZ_SECONDS})
  set_tests_properties(fuzz_${target} PROPERTIES TIMEOUT 600)
endforeach()

# tools/: the `velopose` command line and the libraries that glue the two halves.

# velopose::io — file formats (PCD, KITTI, parameter YAML). The only place that reads files.
add_library(velopose_io
  io/src/atomic_file.cpp
  io/src/calibration_yaml.cpp
  io/src/estimator_params_yaml.cpp
  io/src/point_cloud.cpp
  io/src/scan_io.cpp
  io/src/scenario_yaml.cpp
  io/src/sumo_polygons.cpp)
add_library(velopose::io ALIAS velopose_io)
target_include_directories(velopose_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/io/include>)
target_link_libraries(velopose_io
  PUBLIC velopose::estimator velopose::sim Eigen3::Eigen
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json velopose_warnings)
target_compile_definitions(velopose_io PRIVATE VELOPOSE_CALIBRATION_DIR="${VELOPOSE_CALIBRATION_DIR}")

add_executable(velopose
  cli/main.cpp
  cli/estimate_command.cpp
  cli/simulate_command.cpp)
target_link_libraries(velopose PRIVATE velopose::estimator velopose::sim velopose::io CLI11::CLI11
                      nlohmann_json::nlohmann_json velopose_warnings)

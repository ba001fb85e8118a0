# tools/: the `velopose` command line and the libraries that glue the two halves.

find_package(TBB REQUIRED)

# velopose::style — each method's colour and legend order, shared by the plots and the pictures.
add_library(velopose_style style/src/method_style.cpp)
add_library(velopose::style ALIAS velopose_style)
target_include_directories(velopose_style PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/style/include>
                           $<INSTALL_INTERFACE:include>)
target_link_libraries(velopose_style PRIVATE $<BUILD_INTERFACE:velopose_warnings>)
target_compile_features(velopose_style PUBLIC cxx_std_17)

# velopose::io — file formats (PCD, KITTI, parameter YAML). The only place that reads files.
add_library(velopose_io
  io/src/atomic_file.cpp
  io/src/calibration_yaml.cpp
  io/src/estimator_params_yaml.cpp
  io/src/input_file.cpp
  io/src/kitti_object.cpp
  io/src/point_cloud.cpp
  io/src/scan_io.cpp
  io/src/scenario_yaml.cpp
  io/src/sumo_net.cpp
  io/src/sumo_polygons.cpp)
add_library(velopose::io ALIAS velopose_io)
target_include_directories(velopose_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/io/include>
                           $<INSTALL_INTERFACE:include>)
target_link_libraries(velopose_io
  PUBLIC velopose::estimator velopose::sim Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp $<BUILD_INTERFACE:velopose_warnings>)
target_compile_features(velopose_io PUBLIC cxx_std_17)
target_compile_definitions(velopose_io PRIVATE VELOPOSE_CALIBRATION_DIR="${VELOPOSE_CALIBRATION_DIR}"
                           VELOPOSE_CALIBRATION_FROM_BINDIR="${VELOPOSE_CALIBRATION_FROM_BINDIR}"
                           VELOPOSE_CALIBRATION_INSTALLED_DIR="${VELOPOSE_CALIBRATION_INSTALLED_DIR}")

add_executable(velopose
  cli/main.cpp
  cli/estimate_command.cpp
  cli/simulate_command.cpp
  cli/evaluate_command.cpp
  cli/evaluation.cpp
  cli/render_command.cpp
  cli/replay_command.cpp
  cli/track_command.cpp)
# Plugins (velopose --plugin LIB) resolve velopose's symbols, its estimator registry among them,
# against the executable itself.
set_target_properties(velopose PROPERTIES ENABLE_EXPORTS ON)
target_compile_definitions(velopose PRIVATE VELOPOSE_VERSION="${PROJECT_VERSION}")
target_link_libraries(velopose PRIVATE ${CMAKE_DL_LIBS})
target_link_libraries(velopose PRIVATE velopose::estimator velopose::sim velopose::io velopose::eval velopose::testbed TBB::tbb CLI11::CLI11
                      nlohmann_json::nlohmann_json velopose_warnings)

# velopose::eval — segmentation, metrics, the evaluation's reports (summary.json, CSV, Markdown,
# gnuplot plots).
add_library(velopose_eval
  eval/src/baseline.cpp
  eval/src/ego_motion.cpp
  eval/src/estimate_json.cpp
  eval/src/evaluator.cpp
  eval/src/exec_estimator.cpp
  eval/src/kitti_scan.cpp
  eval/src/metrics.cpp
  eval/src/scan_tracking.cpp
  eval/src/report.cpp
  eval/src/segmentation.cpp
  eval/src/twin.cpp)
add_library(velopose::eval ALIAS velopose_eval)
target_include_directories(velopose_eval PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/eval/include>
                           $<INSTALL_INTERFACE:include>)
target_link_libraries(velopose_eval
  PUBLIC velopose::estimator velopose::sim velopose::io Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE velopose::style TBB::tbb yaml-cpp $<BUILD_INTERFACE:velopose_warnings>)
target_compile_features(velopose_eval PUBLIC cxx_std_17)

# velopose::testbed — the testbed driven from code: a scenario stepped frame by frame, the closed
# loop of `evaluate` over a run folder, the run folder's file names, the reader of objects.csv.
# The command line and the Python module are thin layers over it.
add_library(velopose_testbed
  testbed/src/evaluation.cpp
  testbed/src/objects_csv.cpp
  testbed/src/output_folder.cpp
  testbed/src/replay.cpp
  testbed/src/run_layout.cpp
  testbed/src/scenario.cpp
  testbed/src/simulation.cpp)
add_library(velopose::testbed ALIAS velopose_testbed)
target_include_directories(velopose_testbed PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/testbed/include>
                           $<INSTALL_INTERFACE:include>)
target_link_libraries(velopose_testbed
  PUBLIC velopose::estimator velopose::sim velopose::io velopose::eval nlohmann_json::nlohmann_json
  PRIVATE TBB::tbb $<BUILD_INTERFACE:velopose_warnings>)
target_compile_features(velopose_testbed PUBLIC cxx_std_17)

# velopose::render — off-screen pictures with OSMesa (llvmpipe: no display, no GPU). OSMesa is
# linked alone: with libGL as well, GL calls go to a library without a context and draw nothing.
if(VELOPOSE_BUILD_RENDER)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(OSMesa REQUIRED IMPORTED_TARGET osmesa)
  if(NOT TARGET OpenCV::imgcodecs)
    message(FATAL_ERROR "VELOPOSE_BUILD_RENDER needs OpenCV imgcodecs (Debian: libopencv-imgcodecs-dev); "
                        "or configure with -DVELOPOSE_BUILD_RENDER=OFF")
  endif()
  add_library(velopose_render
    render/src/annotate.cpp
    render/src/camera.cpp
    render/src/image.cpp
    render/src/params.cpp
    render/src/renderer.cpp
    render/src/style.cpp
    render/src/triangulate.cpp)
  add_library(velopose::render ALIAS velopose_render)
  target_include_directories(velopose_render PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/render/include>)
  target_link_libraries(velopose_render PUBLIC Eigen3::Eigen velopose::style
                        PRIVATE PkgConfig::OSMesa OpenCV::imgcodecs OpenCV::imgproc velopose_warnings)
  target_compile_features(velopose_render PUBLIC cxx_std_17)
  # velopose::testbed_render — pictures of a run folder (RunRenderer), over velopose::render.
  add_library(velopose_testbed_render testbed/src/run_renderer.cpp)
  add_library(velopose::testbed_render ALIAS velopose_testbed_render)
  target_link_libraries(velopose_testbed_render PUBLIC velopose::testbed velopose::render
                        PRIVATE nlohmann_json::nlohmann_json $<BUILD_INTERFACE:velopose_warnings>)
  target_compile_features(velopose_testbed_render PUBLIC cxx_std_17)
  target_link_libraries(velopose PRIVATE velopose::render velopose::testbed_render)
  target_compile_definitions(velopose PRIVATE VELOPOSE_HAVE_RENDER)
endif()

# The Python package velopose (pybind11): top-level CMakeLists.txt found Python and pybind11.
if(VELOPOSE_PYTHON)
  add_subdirectory(python)
endif()

# The libraries a user's program links to drive the testbed (find_package(velopose): velopose::testbed, with
# velopose::sim, velopose::io, velopose::eval and velopose::style beneath it), installed and exported with
# velopose::estimator (CMakeLists.txt).
foreach(lib style io eval testbed)
  set_target_properties(velopose_${lib} PROPERTIES EXPORT_NAME ${lib})
  install(DIRECTORY ${lib}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(TARGETS velopose_style velopose_io velopose_eval velopose_testbed EXPORT veloposeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

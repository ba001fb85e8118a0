cmake_minimum_required(VERSION 3.22)
project(velopose VERSION 0.1.0 LANGUAGES CXX)

# velopose: the estimator of "Likelihood-field-model-based Vehicle Pose Estimation with Velodyne"
# and the testbed that scores it. See docs/ and ../shared/docs/design.md.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

option(BUILD_TESTING "Build the GoogleTest suite" ON)
option(VELOPOSE_BUILD_SIM "Build velopose::sim, the HDL-64E simulator (Embree 3, TBB, SUMO)" ON)
option(VELOPOSE_BUILD_TOOLS "Build velopose::io, velopose::eval and the velopose command line (needs VELOPOSE_BUILD_SIM)" ON)
option(VELOPOSE_BUILD_BENCHMARKS "Build the Google Benchmark binaries (skipped with a message without Google Benchmark)" ON)
option(VELOPOSE_WERROR "Treat compiler warnings as errors" OFF)
option(VELOPOSE_BUILD_FUZZERS "Build the libFuzzer targets of the readers (clang; tests/fuzz/)" OFF)
option(VELOPOSE_BUILD_RENDER "Build velopose::render and `velopose render` (OSMesa, OpenCV imgcodecs; with VELOPOSE_BUILD_TOOLS)" ON)
option(VELOPOSE_BUILD_PYTHON
       "Build the Python package velopose (pybind11, with VELOPOSE_BUILD_TOOLS; skipped with a message without it)" ON)
if(VELOPOSE_BUILD_FUZZERS AND NOT VELOPOSE_BUILD_TOOLS)
  message(FATAL_ERROR "VELOPOSE_BUILD_FUZZERS needs VELOPOSE_BUILD_TOOLS: the fuzzed readers are velopose::io's")
endif()
if(VELOPOSE_BUILD_TOOLS AND NOT VELOPOSE_BUILD_SIM)
  message(FATAL_ERROR "VELOPOSE_BUILD_TOOLS needs VELOPOSE_BUILD_SIM: the command line simulates and replays scans. "
                      "For the estimator alone: -DVELOPOSE_BUILD_SIM=OFF -DVELOPOSE_BUILD_TOOLS=OFF")
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # Not forced: a user's -DCMAKE_BUILD_TYPE wins. Release is what the figures in docs/ use.
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The estimator's dependencies; the simulator and the tools find their own.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCVLite REQUIRED)        # cmake/FindOpenCVLite.cmake: core + imgproc
if(VELOPOSE_BUILD_TOOLS)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(yaml-cpp REQUIRED)
endif()

# The Python module (tools/python/): found here, before any library is declared, because the static libraries it links
# must then be position-independent code.
set(VELOPOSE_PYTHON OFF)
if(VELOPOSE_BUILD_PYTHON AND NOT VELOPOSE_BUILD_TOOLS)
  message(STATUS "velopose: the Python module is not built: it needs VELOPOSE_BUILD_TOOLS")
elseif(VELOPOSE_BUILD_PYTHON)
  # Debian's interpreter, the one python3-numpy and python3-pytest belong to, unless the user names another.
  if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter the module is built for")
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND)
    find_package(pybind11 CONFIG)
  endif()
  if(NOT Python3_FOUND)
    message(STATUS "velopose: Python 3 (interpreter and headers) not found, the Python module is not built "
                   "(Debian: python3-dev)")
  elseif(NOT pybind11_FOUND)
    message(STATUS "velopose: pybind11 not found, the Python module is not built (Debian: pybind11-dev)")
  else()
    set(VELOPOSE_PYTHON ON)
    # The libraries are static; the module is a shared object they are linked into.
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  endif()
endif()

# Our warning flags, linked privately (as $<BUILD_INTERFACE:velopose_warnings> by installed targets): not installed, so
# a project using the installed package compiles with its own flags.
add_library(velopose_warnings INTERFACE)
target_compile_options(velopose_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       $<$<BOOL:${VELOPOSE_WERROR}>:-Werror>)

add_subdirectory(estimator)
if(VELOPOSE_BUILD_SIM)
  add_subdirectory(sim)
  add_subdirectory(scenarios)  # their SUMO networks, built with the netconvert sim/ finds
endif()
if(VELOPOSE_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
  if(VELOPOSE_BUILD_FUZZERS)
    add_subdirectory(tests/fuzz)
  endif()
endif()

# Install and export velopose::estimator, so a user's project can find_package(velopose) and
# implement (and register) its own PoseEstimator against it; and the command line when it is built.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set_target_properties(velopose_estimator PROPERTIES EXPORT_NAME estimator)
install(TARGETS velopose_estimator EXPORT veloposeTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY estimator/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(VELOPOSE_BUILD_TOOLS)
  install(TARGETS velopose RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
set(VELOPOSE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/velopose)
install(EXPORT veloposeTargets NAMESPACE velopose:: DESTINATION ${VELOPOSE_CMAKE_DIR})
configure_package_config_file(cmake/veloposeConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/veloposeConfig.cmake
                              INSTALL_DESTINATION ${VELOPOSE_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/veloposeConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/veloposeConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/veloposeConfigVersion.cmake
              cmake/FindOpenCVLite.cmake
        DESTINATION ${VELOPOSE_CMAKE_DIR})
if(VELOPOSE_BUILD_TOOLS)
  install(FILES cmake/FindSumo.cmake DESTINATION ${VELOPOSE_CMAKE_DIR})
endif()

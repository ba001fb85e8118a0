# velopose::sim: the HDL-64E S2 model, the Embree world, ground truth. Knows nothing of the
# estimator; does no file I/O (calibration and scan files are velopose::io's).
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(Sumo REQUIRED)  # cmake/FindSumo.cmake

add_library(velopose_sim
  src/body.cpp
  src/calibration.cpp
  src/chunk_tracer.cpp
  src/embree_scene.cpp
  src/ground_truth.cpp
  src/hdl64e_model.cpp
  src/hdl64e_scanner.cpp
  src/ray_table.cpp
  src/return_model.cpp
  src/spin_motion.cpp
  src/surface_table.cpp
  src/sumo_backend_libsumo.cpp
  src/sumo_backend_libtraci.cpp
  src/sumo_traffic.cpp
  src/trajectory.cpp
  src/types.cpp
  src/versions.cpp)
add_library(velopose::sim ALIAS velopose_sim)
target_include_directories(velopose_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(velopose_sim
  PUBLIC Eigen3::Eigen
  PRIVATE embree TBB::tbb Sumo::libsumo Sumo::libtraci $<BUILD_INTERFACE:velopose_warnings>)
target_compile_features(velopose_sim PUBLIC cxx_std_17)
set_target_properties(velopose_sim PROPERTIES POSITION_INDEPENDENT_CODE ON)
# The scalar lanes (sim/src/lane_form.h) round every operation as the SSE lanes do, on targets
# with fused multiply-add too.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(velopose_sim PRIVATE -ffp-contract=off)
endif()
# The bundled calibrations (sim/calibration/): io resolves names like 64e_s2-nominal. Installed to
# <prefix>/<datadir>/velopose/calibration, which an installed binary finds from its own place by
# VELOPOSE_CALIBRATION_FROM_BINDIR; binaries in the build tree read the source tree's.
include(GNUInstallDirs)
set(VELOPOSE_CALIBRATION_DIR "${CMAKE_CURRENT_SOURCE_DIR}/calibration" CACHE PATH
    "Directory of the bundled HDL-64E calibration files for binaries in the build tree")
set(VELOPOSE_CALIBRATION_INSTALL_DIR "${CMAKE_INSTALL_DATADIR}/velopose/calibration")
file(RELATIVE_PATH VELOPOSE_CALIBRATION_FROM_BINDIR "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}"
     "${CMAKE_INSTALL_PREFIX}/${VELOPOSE_CALIBRATION_INSTALL_DIR}")
set(VELOPOSE_CALIBRATION_FROM_BINDIR "${VELOPOSE_CALIBRATION_FROM_BINDIR}" PARENT_SCOPE)
# Where they are once installed, for programs outside the prefix's bin/ that link the installed libraries.
set(VELOPOSE_CALIBRATION_INSTALLED_DIR "${CMAKE_INSTALL_PREFIX}/${VELOPOSE_CALIBRATION_INSTALL_DIR}" PARENT_SCOPE)
install(DIRECTORY calibration/ DESTINATION ${VELOPOSE_CALIBRATION_INSTALL_DIR} FILES_MATCHING PATTERN "*.yaml")

set_target_properties(velopose_sim PROPERTIES EXPORT_NAME sim)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS velopose_sim EXPORT veloposeTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

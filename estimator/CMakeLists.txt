# velopose::estimator: the pure algorithm. Eigen and OpenCV imgproc only: no file I/O, no printing.
add_library(velopose_estimator
  src/likelihood_field_model.cpp
  src/given_size_lfm_estimator.cpp
  src/lfm_estimator.cpp
  src/lshape_estimator.cpp
  src/params.cpp
  src/petrovskaya_estimator.cpp
  src/point_preparation.cpp
  src/pose_estimator.cpp
  src/scaling_series.cpp
  src/size_evidence.cpp
  src/sized_lfm_estimator.cpp
  src/tracker.cpp
  src/types.cpp
  src/range_image.cpp
  src/rng.cpp
  src/virtual_scan.cpp)
add_library(velopose::estimator ALIAS velopose_estimator)
target_include_directories(velopose_estimator PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(velopose_estimator
  PUBLIC Eigen3::Eigen
  PRIVATE OpenCV::imgproc $<BUILD_INTERFACE:velopose_warnings>)
target_compile_features(velopose_estimator PUBLIC cxx_std_17)
set_target_properties(velopose_estimator PROPERTIES POSITION_INDEPENDENT_CODE ON)

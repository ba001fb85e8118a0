# A user's project: find the installed velopose, implement and register a method, run it.
# Built and run by tests/find_package/run.sh (ctest: find_package_user_method).
cmake_minimum_required(VERSION 3.22)
project(velopose_user LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(velopose 0.1 REQUIRED)
add_executable(user_method main.cpp)
target_link_libraries(user_method PRIVATE velopose::estimator)

# The same method as a plugin of the installed command line: a MODULE built against the headers,
# not linking velopose::estimator (the velopose executable provides it, registry included).
add_library(user_plugin MODULE plugin.cpp)
target_include_directories(user_plugin PRIVATE $<TARGET_PROPERTY:velopose::estimator,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(user_plugin PRIVATE Eigen3::Eigen)

# The testbed from C++, when the installed package has it (a build with the tools).
if(TARGET velopose::testbed)
  add_executable(user_testbed testbed.cpp)
  target_link_libraries(user_testbed PRIVATE velopose::testbed)
endif()

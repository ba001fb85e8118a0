# tools/python/: the Python package velopose, built into ${PROJECT_BINARY_DIR}/python/velopose/ (docs/python.md):
# the pybind11 module _velopose and the pure-Python files that re-export it.

set(VELOPOSE_PYTHON_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "The folder to put on PYTHONPATH for velopose")

pybind11_add_module(velopose_python MODULE src/module.cpp)
set_target_properties(velopose_python PROPERTIES OUTPUT_NAME _velopose
                      LIBRARY_OUTPUT_DIRECTORY ${VELOPOSE_PYTHON_DIR}/velopose)
target_compile_definitions(velopose_python PRIVATE VELOPOSE_VERSION="${PROJECT_VERSION}")
target_link_libraries(velopose_python PRIVATE velopose::estimator velopose::io velopose::eval velopose::testbed TBB::tbb
                      nlohmann_json::nlohmann_json velopose_warnings)

set(VELOPOSE_PYTHON_FILES __init__.py __init__.pyi py.typed)
foreach(f IN LISTS VELOPOSE_PYTHON_FILES)
  configure_file(velopose/${f} ${VELOPOSE_PYTHON_DIR}/velopose/${f} COPYONLY)
endforeach()

# Debian's layout: the interpreter's own packages under /usr go to lib/python3/dist-packages; under any other prefix
# (/usr/local by default) to lib/python3.X/dist-packages, which Debian's /usr/bin/python3 reads for /usr/local.
# -DVELOPOSE_PYTHON_INSTALL_DIR=DIR (relative to the prefix) puts it elsewhere.
if(NOT VELOPOSE_PYTHON_INSTALL_DIR)
  if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
    set(VELOPOSE_PYTHON_INSTALL_DIR lib/python3/dist-packages)
  else()
    set(VELOPOSE_PYTHON_INSTALL_DIR lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
  endif()
endif()
install(TARGETS velopose_python LIBRARY DESTINATION ${VELOPOSE_PYTHON_INSTALL_DIR}/velopose)
list(TRANSFORM VELOPOSE_PYTHON_FILES PREPEND ${VELOPOSE_PYTHON_DIR}/velopose/)
install(FILES ${VELOPOSE_PYTHON_FILES} DESTINATION ${VELOPOSE_PYTHON_INSTALL_DIR}/velopose)

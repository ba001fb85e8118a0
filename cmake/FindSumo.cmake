# Finds SUMO's C++ client libraries from Debian's `sumo` package: libsumocpp (in process) and
# libtracicpp (TraCI to a running sumo), headers in libsumo/. Defines Sumo::libsumo, Sumo::libtraci.
find_path(Sumo_INCLUDE_DIR NAMES libsumo/libsumo.h)
find_library(Sumo_LIBSUMO_LIBRARY NAMES sumocpp)
find_library(Sumo_LIBTRACI_LIBRARY NAMES tracicpp)
find_program(Sumo_NETCONVERT NAMES netconvert)
include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(Sumo REQUIRED_VARS Sumo_INCLUDE_DIR Sumo_LIBSUMO_LIBRARY Sumo_NETCONVERT)
if(Sumo_FOUND AND NOT TARGET Sumo::libsumo)
  add_library(Sumo::libsumo UNKNOWN IMPORTED)
  set_target_properties(Sumo::libsumo PROPERTIES IMPORTED_LOCATION "${Sumo_LIBSUMO_LIBRARY}"
                        INTERFACE_INCLUDE_DIRECTORIES "${Sumo_INCLUDE_DIR}")
  if(Sumo_LIBTRACI_LIBRARY)
    add_library(Sumo::libtraci UNKNOWN IMPORTED)
    set_target_properties(Sumo::libtraci PROPERTIES IMPORTED_LOCATION "${Sumo_LIBTRACI_LIBRARY}"
                          INTERFACE_INCLUDE_DIRECTORIES "${Sumo_INCLUDE_DIR}")
  endif()
endif()
mark_as_advanced(Sumo_INCLUDE_DIR Sumo_LIBSUMO_LIBRARY Sumo_LIBTRACI_LIBRARY Sumo_NETCONVERT)

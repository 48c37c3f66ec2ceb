# Fails when a file of an onboard component includes anything outside its
# allow-list. COMPONENT=flight (default): the C++ standard library, POSIX and
# compiler intrinsics, Eigen, flight/ itself, the shared common/ and the
# Eigen-only formation geometry; the onboard runtime must never reach the
# design tools' libraries (Ipopt, NLopt, OpenCV, nlohmann, SLICOT). CLI11
# (header-only) only in fly_command.cpp, the command line.
# COMPONENT=common: the standard library, POSIX, intrinsics, Eigen and common/
# itself (both the design tools and flight/ link it, so it depends on neither).
# Usage: cmake -DCHECK_DIR=<source>/flight [-DCOMPONENT=flight|common] [-DMIN_FILES=10] -P check_includes.cmake
if(NOT DEFINED COMPONENT)
  set(COMPONENT flight)
endif()
file(GLOB sources "${CHECK_DIR}/*.hpp" "${CHECK_DIR}/*.cpp")
set(bad "")
foreach(f ${sources})
  get_filename_component(name "${f}" NAME)
  file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include")
  foreach(line ${lines})
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*" "" inc "${line}")
    string(REGEX REPLACE "[ \t]*//.*$" "" inc "${inc}")
    string(STRIP "${inc}" inc)
    if(inc MATCHES "^<[a-z0-9_]+>$")                                    # the C++ standard library
    elseif(inc MATCHES "^<(unistd|fcntl|time|signal|errno|sched|spawn|cpuid|immintrin)\\.h>$")  # POSIX, intrinsics
    elseif(inc MATCHES "^<(sys|netinet|arpa)/[a-z0-9_]+\\.h>$")         # POSIX
    elseif(inc MATCHES "^\"common/[a-z0-9_]+\\.hpp\"$")                 # the shared utilities
    elseif(inc MATCHES "^<Eigen/[A-Za-z]+>$")                        # Eigen
    elseif(COMPONENT STREQUAL "flight" AND inc MATCHES "^\"flight/[a-z0-9_]+\\.hpp\"$")  # the onboard runtime itself
    elseif(COMPONENT STREQUAL "flight" AND inc MATCHES "^\"synthesis/formation/((polar|spherical)_partition|cell_controllers|spherical_controllers)\\.hpp\"$")  # the Eigen-only geometry
    elseif(COMPONENT STREQUAL "flight" AND inc STREQUAL "<sodium.h>")  # libsodium: the links' authentication
    elseif(COMPONENT STREQUAL "flight" AND inc STREQUAL "<CLI/CLI.hpp>" AND name STREQUAL "fly_command.cpp")  # CLI11, the command line only
    else()
      list(APPEND bad "${COMPONENT}/${name}: #include ${inc}")
    endif()
  endforeach()
endforeach()
if(NOT DEFINED MIN_FILES)
  set(MIN_FILES 10)
endif()
list(LENGTH sources n)
if(n LESS MIN_FILES)
  message(FATAL_ERROR "check_includes: only ${n} files under ${CHECK_DIR}: wrong folder?")
endif()
if(bad)
  string(REPLACE ";" "\n  " bad "${bad}")
  message(FATAL_ERROR "${COMPONENT}/ includes outside its allow-list (tests/flight/check_includes.cmake):\n  ${bad}")
endif()
message(STATUS "check_includes: ${n} files of ${COMPONENT}/, every include allowed")

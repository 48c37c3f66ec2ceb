cmake_minimum_required(VERSION 3.25)
project(hfc VERSION 0.1.0 LANGUAGES C CXX)

# hfc: controller-design workbench for hybrid formation control of unmanned
# helicopters. One folder per component; dependencies point one way:
#   common                                   (shared utilities: standard library, POSIX, Eigen)
#   synthesis <- analysis <- design          (design tools, may use NLopt/Ipopt/OpenCV)
#   flight                                   (onboard runtime: common and Eigen, never the heavy libraries)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HFC_BUILD_TESTS "Build the test suite" ON)
option(HFC_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
# The onboard runtime alone: flight/ and the Eigen-only formation geometry it
# uses, with the flight tests (which need GoogleTest and nlohmann, and gain
# sets exported elsewhere: -DHFC_TEST_GAINSET_DIR=...). No LAPACK, NLopt,
# Ipopt, OpenCV or SLICOT is looked for.
option(HFC_FLIGHT_ONLY "Build only the onboard runtime (flight/) and its tests" OFF)
# AddressSanitizer + UndefinedBehaviorSanitizer on everything built (at -O1 so
# that whole missions fly in reasonable time; scripts/sanitizer-check.sh).
option(HFC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(HFC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# libsodium (Debian libsodium-dev): the links' authentication, flight-only
# builds included. Found without pkg-config (the bare flight-only build has none).
find_path(SODIUM_INCLUDE_DIR sodium.h REQUIRED)
find_library(SODIUM_LIBRARY sodium REQUIRED)
# CLI11 (Debian libcli11-dev, header-only): the command lines of hfc-fly and hfc-design.
find_package(CLI11 CONFIG REQUIRED)
add_library(hfc_sodium INTERFACE)
target_include_directories(hfc_sodium INTERFACE ${SODIUM_INCLUDE_DIR})
target_link_libraries(hfc_sodium INTERFACE ${SODIUM_LIBRARY})
if(NOT HFC_FLIGHT_ONLY)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(LAPACK REQUIRED)
  find_package(NLopt REQUIRED)
  find_package(Threads REQUIRED)
  # Optional: hfc-campaign spreads samples over MPI ranks where OpenMPI is installed.
  find_package(MPI COMPONENTS C)
endif()

execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE HFC_GIT_COMMIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT HFC_GIT_COMMIT)
  set(HFC_GIT_COMMIT "unknown")
endif()

add_compile_options(-Wall -Wextra -Wpedantic)

if(HFC_FLIGHT_ONLY)
  add_subdirectory(common)
  add_subdirectory(synthesis/formation)  # the geometry part only
  add_subdirectory(flight)
  if(HFC_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests/common)
    add_subdirectory(tests/flight)
  endif()
  include(cmake/packaging.cmake)
  return()
endif()

add_subdirectory(common)
add_subdirectory(synthesis)
add_subdirectory(analysis)
add_subdirectory(design)
add_subdirectory(flight)
add_subdirectory(plots)

if(HFC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
include(cmake/packaging.cmake)

find_package(GTest REQUIRED)
include(GoogleTest)
find_library(SLICOT_LIBRARY NAMES slicot REQUIRED)

# hfc_test(NAME LABELS label [FIXTURE f] sources...): one GoogleTest
# executable whose tests carry one CTest label (docs/testing.md):
#   fast     the edit-compile-test loop: `ctest -L fast` (no exported gain sets, no browser)
#   slow     whole designs and exports, flights, figures, CAREX
#   browser  headless Chromium;  process  several processes over UDP;  fuzz  libFuzzer
# (one label each: gtest_discover_tests loses a list value; `ctest -LE fast` runs the rest)
# (the flight tests, which link the flight library alone, are in flight/CMakeLists.txt)
function(hfc_test name)
  cmake_parse_arguments(T "" "FIXTURE;LABELS" "" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE hfc_design_core GTest::gtest_main ${SLICOT_LIBRARY} ${LAPACK_LIBRARIES} gfortran)
  target_compile_definitions(${name} PRIVATE HFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # hfc-design reads its default specs from here (it never falls back to the source tree)
  set(props LABELS "${T_LABELS}" ENVIRONMENT "HFC_DATA_DIR=${PROJECT_SOURCE_DIR}/data")
  if(T_FIXTURE)
    list(APPEND props FIXTURES_REQUIRED ${T_FIXTURE})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

# The gain sets the flight tests fly, exported once per test run.
set(HFC_TEST_GAINSET_DIR ${CMAKE_BINARY_DIR}/test_gainsets)
add_test(NAME gainsets.export COMMAND sh -c "mkdir -p '${HFC_TEST_GAINSET_DIR}' && \
for g in single_vehicle flight_test_2d flight_test_2d_accel formation_3d formation_3d_accel simulation_2d synthetic_coupled lynx wedge_4 wedge_4_hold flight_test_2d_hold ring_8 column_4_chain; do \
'$<TARGET_FILE:hfc-design>' gains export '${PROJECT_SOURCE_DIR}/data/gainsets/'$g.json --out '${HFC_TEST_GAINSET_DIR}/'$g.json > /dev/null || exit 1; done")
set_tests_properties(gainsets.export PROPERTIES FIXTURES_SETUP gainsets LABELS slow)

# The Debian packages (cmake/packaging.cmake) made, hfc-flight unpacked and flying from its installed files.
add_test(NAME package.flight COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${CMAKE_BINARY_DIR} ${CMAKE_INSTALL_PREFIX}
  ${HFC_TEST_GAINSET_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(package.flight PROPERTIES FIXTURES_REQUIRED gainsets LABELS slow RUN_SERIAL TRUE)

hfc_test(test_synthesis LABELS fast
  synthesis/test_riccati.cpp
  synthesis/test_hamiltonian_eigenvalues.cpp
  synthesis/test_hinf_state_feedback.cpp
  synthesis/test_feedforward.cpp
  synthesis/test_weight_calibration.cpp)
hfc_test(test_carex LABELS slow synthesis/test_carex.cpp)
hfc_test(test_analysis LABELS fast
  analysis/test_hinf_norm.cpp
  analysis/test_characteristic_loci.cpp
  analysis/test_gain_certificate.cpp
  analysis/test_stability_margins.cpp
  analysis/test_tuning_margin.cpp
  analysis/test_small_gain_box.cpp
  analysis/test_time_response.cpp
  analysis/test_switch_blends.cpp
  analysis/test_reach_time.cpp
  analysis/test_obstacle_clearance.cpp
  analysis/test_hold_wind.cpp)
hfc_test(test_design LABELS slow FIXTURE gainsets design/test_design_command.cpp design/test_gain_set_export.cpp design/test_gain_set_signing.cpp
  design/test_mat_export.cpp design/test_reconfiguration_design.cpp design/test_other_airframes.cpp design/test_reach_time_flight.cpp)
target_link_libraries(test_design PRIVATE hfc_mat_export)
hfc_test(test_html_report LABELS browser FIXTURE gainsets design/test_html_report.cpp)
target_link_libraries(test_html_report PRIVATE hfc_plots)  # OpenCV reads the PDF's page and the screenshot
hfc_test(test_campaign LABELS slow FIXTURE gainsets design/test_campaign.cpp)
target_compile_definitions(test_campaign PRIVATE HFC_CAMPAIGN_EXE="$<TARGET_FILE:hfc-campaign>" HFC_FLY_EXE="$<TARGET_FILE:hfc-fly>"
  HFC_TEST_GAINSET_DIR="${HFC_TEST_GAINSET_DIR}" HFC_MPIEXEC="$<$<BOOL:${MPI_C_FOUND}>:${MPIEXEC_EXECUTABLE}>")
add_dependencies(test_campaign hfc-campaign hfc-fly)
foreach(t test_design test_html_report)
  target_compile_definitions(${t} PRIVATE HFC_DESIGN_EXE="$<TARGET_FILE:hfc-design>" HFC_FLY_EXE="$<TARGET_FILE:hfc-fly>" HFC_TEST_GAINSET_DIR="${HFC_TEST_GAINSET_DIR}")
  add_dependencies(${t} hfc-design)
endforeach()

if(HFC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_design bench/bench_design.cpp)
  target_include_directories(bench_design PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(bench_design PRIVATE hfc_design_core benchmark::benchmark ${SLICOT_LIBRARY} ${LAPACK_LIBRARIES} gfortran)
  target_compile_definitions(bench_design PRIVATE HFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

hfc_test(test_formation LABELS fast formation/test_partition.cpp formation/test_cell_controllers.cpp formation/test_acceleration_bound.cpp
  formation/test_formation_shape.cpp formation/test_reconfiguration.cpp)
hfc_test(test_formation_3d LABELS slow formation/test_spherical_controllers.cpp)
target_link_libraries(test_formation PRIVATE hfc_formation)
target_link_libraries(test_formation_3d PRIVATE hfc_formation)
if(HFC_BUILD_BENCHMARKS)
  add_executable(bench_formation bench/bench_formation.cpp)
  target_include_directories(bench_formation PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(bench_formation PRIVATE hfc_analysis hfc_formation benchmark::benchmark)
endif()

# The onboard supervisor stepper is tested against the DES closed loop it was built from.
hfc_test(test_des LABELS fast des/test_automaton.cpp des/test_scenario.cpp des/test_export.cpp allocation_counter.cpp
  des/test_nonconflict.cpp des/test_multi_follower.cpp
  flight/test_supervisor_stepper.cpp)
target_link_libraries(test_des PRIVATE hfc_des hfc_formation)
if(HFC_BUILD_BENCHMARKS)
  add_executable(bench_des bench/bench_des.cpp)
  target_include_directories(bench_des PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(bench_des PRIVATE hfc_analysis benchmark::benchmark)
endif()

add_subdirectory(common)  # the shared utilities' tests (also built with HFC_FLIGHT_ONLY)
add_subdirectory(flight)  # the flight tests: they link the flight library alone (also built with HFC_FLIGHT_ONLY)
if(HFC_BUILD_BENCHMARKS)
  add_executable(bench_flight bench/bench_flight.cpp allocation_counter.cpp)
  target_include_directories(bench_flight PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(bench_flight PRIVATE hfc_design_core benchmark::benchmark)
  target_compile_definitions(bench_flight PRIVATE HFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_executable(bench_campaign bench/bench_campaign.cpp)
  target_link_libraries(bench_campaign PRIVATE hfc_design_core benchmark::benchmark)
  target_compile_definitions(bench_campaign PRIVATE HFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HFC_TEST_GAINSET_DIR="${HFC_TEST_GAINSET_DIR}")
  add_executable(bench_gain_set bench/bench_gain_set.cpp)
  target_link_libraries(bench_gain_set PRIVATE hfc_design_core benchmark::benchmark)
  target_compile_definitions(bench_gain_set PRIVATE HFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

hfc_test(test_plots LABELS slow FIXTURE gainsets plots/test_figure.cpp plots/test_flight_figures.cpp plots/test_formation_figures.cpp plots/test_vector_figures.cpp)
target_link_libraries(test_plots PRIVATE hfc_plots)
target_compile_definitions(test_plots PRIVATE HFC_TEST_GAINSET_DIR="${HFC_TEST_GAINSET_DIR}")
if(HFC_BUILD_BENCHMARKS)
  add_executable(bench_plots bench/bench_plots.cpp)
  target_link_libraries(bench_plots PRIVATE hfc_design_core hfc_plots benchmark::benchmark)
  target_compile_definitions(bench_plots PRIVATE HFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# Fuzzing the gain-set and mission loaders (libFuzzer, clang from Debian's clang-14 and
# libclang-rt-14-dev), built outside the GCC build with the sanitizers, run for
# a bounded time from the seeds the "gainsets" fixture exports. The target is
# not part of ALL (its clang build takes ~55 s): its own test builds it, so
# `cmake --build` stays quick and `ctest -L fuzz` builds what it runs.
find_program(HFC_FUZZ_CXX NAMES clang++-14 clang++)
if(HFC_FUZZ_CXX)
  get_target_property(HFC_EIGEN_INCLUDE Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  set(HFC_FUZZ_SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_gain_set_loader.cpp
    ${PROJECT_SOURCE_DIR}/common/json.cpp ${PROJECT_SOURCE_DIR}/common/sha256.cpp
    ${PROJECT_SOURCE_DIR}/common/packed_array.cpp ${PROJECT_SOURCE_DIR}/flight/gain_set.cpp ${PROJECT_SOURCE_DIR}/flight/airframe.cpp ${PROJECT_SOURCE_DIR}/flight/gain_set_judge.cpp ${PROJECT_SOURCE_DIR}/flight/small_gain_box.cpp
    ${PROJECT_SOURCE_DIR}/flight/signal_map.cpp ${PROJECT_SOURCE_DIR}/flight/mission.cpp ${PROJECT_SOURCE_DIR}/flight/coordination_layer.cpp
    ${PROJECT_SOURCE_DIR}/synthesis/formation/polar_partition.cpp
    ${PROJECT_SOURCE_DIR}/synthesis/formation/spherical_partition.cpp
    ${PROJECT_SOURCE_DIR}/synthesis/formation/cell_controllers.cpp
    ${PROJECT_SOURCE_DIR}/synthesis/formation/spherical_controllers.cpp)
  set(HFC_FUZZ_EXE ${CMAKE_CURRENT_BINARY_DIR}/fuzz_gain_set_loader)
  add_custom_command(OUTPUT ${HFC_FUZZ_EXE}
    COMMAND ${HFC_FUZZ_CXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
            -I${PROJECT_SOURCE_DIR} -I${HFC_EIGEN_INCLUDE} ${HFC_FUZZ_SOURCES} -o ${HFC_FUZZ_EXE}
    DEPENDS ${HFC_FUZZ_SOURCES} ${PROJECT_SOURCE_DIR}/flight/gain_set.hpp ${PROJECT_SOURCE_DIR}/common/json.hpp
            ${PROJECT_SOURCE_DIR}/common/strict_reader.hpp ${PROJECT_SOURCE_DIR}/flight/airframe.hpp ${PROJECT_SOURCE_DIR}/flight/signal_map.hpp
            ${PROJECT_SOURCE_DIR}/flight/mission.hpp ${PROJECT_SOURCE_DIR}/flight/coordination_layer.hpp
    COMMENT "Building the gain-set loader fuzz target (clang, libFuzzer, ASan, UBSan)")
  add_custom_target(fuzz_gain_set_loader DEPENDS ${HFC_FUZZ_EXE})
  set(HFC_FUZZ_DIR ${CMAKE_CURRENT_BINARY_DIR}/fuzz_gain_set_loader.d)
  add_test(NAME fuzz.gain_set_loader.build
    COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target fuzz_gain_set_loader)
  add_test(NAME fuzz.gain_set_loader.seeds
    COMMAND sh -c "rm -rf '${HFC_FUZZ_DIR}' && mkdir -p '${HFC_FUZZ_DIR}/seeds' '${HFC_FUZZ_DIR}/work' && \
cp '${HFC_TEST_GAINSET_DIR}/single_vehicle.json' '${HFC_TEST_GAINSET_DIR}/flight_test_2d.json' '${HFC_TEST_GAINSET_DIR}/column_4_chain.json' '${HFC_FUZZ_DIR}/seeds/' && cp '${PROJECT_SOURCE_DIR}/data/missions/chapter3.json' '${HFC_FUZZ_DIR}/seeds/mission_chapter3.json' && cp '${PROJECT_SOURCE_DIR}/data/missions/wedge_4_obstacle/f1.json' '${HFC_FUZZ_DIR}/seeds/mission_reconfigure.json' && printf '%s' '{\"schema\":\"hfc.mission/1\",\"hold_drag_limit_m\":12.5,\"tasks\":[{\"mode\":\"Vel\"}]}' > '${HFC_FUZZ_DIR}/seeds/mission_limit.json'")
  set_tests_properties(fuzz.gain_set_loader.build PROPERTIES FIXTURES_SETUP fuzz_target TIMEOUT 600 LABELS fuzz)
  set_tests_properties(fuzz.gain_set_loader.seeds PROPERTIES FIXTURES_SETUP fuzz_seeds FIXTURES_REQUIRED gainsets LABELS fuzz)
  # 30 s of mutations; any crash, leak, sanitizer report or hang (> 10 s per input) fails the test.
  add_test(NAME fuzz.gain_set_loader
    COMMAND ${HFC_FUZZ_EXE} -max_total_time=30 -timeout=10 -rss_limit_mb=4096 -print_final_stats=1
            ${HFC_FUZZ_DIR}/work ${HFC_FUZZ_DIR}/seeds)
  set_tests_properties(fuzz.gain_set_loader PROPERTIES FIXTURES_REQUIRED "fuzz_target;fuzz_seeds" TIMEOUT 120 LABELS fuzz)
else()
  message(WARNING "clang++ not found: the gain-set loader fuzz target is not built (scripts/install-deps.sh installs it)")
endif()

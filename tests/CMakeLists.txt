find_package(GTest REQUIRED)
include(GoogleTest)
find_library(SLICOT_LIBRARY NAMES slicot REQUIRED)

function(hfc_test name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE hfc_design_core GTest::gtest_main ${SLICOT_LIBRARY} ${LAPACK_LIBRARIES} gfortran)
  target_compile_definitions(${name} PRIVATE HFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

hfc_test(test_synthesis
  synthesis/test_riccati.cpp
  synthesis/test_hinf_state_feedback.cpp
  synthesis/test_feedforward.cpp
  synthesis/test_weight_calibration.cpp)
hfc_test(test_analysis
  analysis/test_hinf_norm.cpp
  analysis/test_characteristic_loci.cpp
  analysis/test_tuning_margin.cpp
  analysis/test_time_response.cpp)
hfc_test(test_design design/test_design_command.cpp design/test_gain_set_export.cpp)
target_compile_definitions(test_design PRIVATE HFC_DESIGN_EXE="$<TARGET_FILE:hfc-design>")
add_dependencies(test_design hfc-design)

if(HFC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(bench_design bench/bench_design.cpp)
  target_include_directories(bench_design PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(bench_design PRIVATE hfc_design_core benchmark::benchmark ${SLICOT_LIBRARY} ${LAPACK_LIBRARIES} gfortran)
  target_compile_definitions(bench_design PRIVATE HFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

hfc_test(test_formation
  formation/test_partition.cpp
  formation/test_cell_controllers.cpp
  formation/test_spherical_controllers.cpp)
target_link_libraries(test_formation PRIVATE hfc_formation)
if(HFC_BUILD_BENCHMARKS)
  add_executable(bench_formation bench/bench_formation.cpp)
  target_link_libraries(bench_formation PRIVATE hfc_analysis hfc_formation benchmark::benchmark)
endif()

hfc_test(test_des des/test_automaton.cpp des/test_scenario.cpp des/test_export.cpp)
target_link_libraries(test_des PRIVATE hfc_des hfc_formation)
if(HFC_BUILD_BENCHMARKS)
  add_executable(bench_des bench/bench_des.cpp)
  target_link_libraries(bench_des PRIVATE hfc_analysis benchmark::benchmark)
endif()

hfc_test(test_flight flight/test_supervisor_stepper.cpp flight/test_sha256.cpp flight/test_json.cpp
  flight/test_gain_set_loader.cpp)
target_link_libraries(test_flight PRIVATE hfc_des hfc_flight)

hfc_test(test_plots plots/test_figure.cpp)
target_link_libraries(test_plots PRIVATE hfc_plots)

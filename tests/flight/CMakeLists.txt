# The flight tests: they link the flight library (and GoogleTest, nlohmann for
# editing gain-set files) and nothing of the design tools, so they build in
# the flight-only configuration too (HFC_FLIGHT_ONLY, scripts/sanitizer-check.sh).
# The gain sets they fly come from the "gainsets" CTest fixture of the full
# build; a flight-only build is pointed at them with -DHFC_TEST_GAINSET_DIR.
find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
include(GoogleTest)
if(HFC_FLIGHT_ONLY)
  set(HFC_TEST_GAINSET_DIR "" CACHE PATH "Folder of the exported test gain sets (a full build's build/test_gainsets)")
  if(NOT HFC_TEST_GAINSET_DIR)
    message(FATAL_ERROR "HFC_FLIGHT_ONLY tests: set -DHFC_TEST_GAINSET_DIR to a folder of exported gain sets (a full build's build/test_gainsets)")
  endif()
endif()

# hfc-fly as a shell command: under the cross-compiling emulator when the
# flight side is built for another machine (cmake/aarch64-linux-gnu.cmake).
set(HFC_FLY_COMMAND "$<TARGET_FILE:hfc-fly>")
if(CMAKE_CROSSCOMPILING_EMULATOR)
  list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " emulator)
  set(HFC_FLY_COMMAND "${emulator} $<TARGET_FILE:hfc-fly>")
endif()

function(hfc_flight_test name label)
  add_executable(${name} ${ARGN})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(${name} PRIVATE hfc_flight hfc_sodium nlohmann_json::nlohmann_json GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE HFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HFC_TEST_GAINSET_DIR="${HFC_TEST_GAINSET_DIR}"
                                             HFC_FLY_EXE="$<TARGET_FILE:hfc-fly>" HFC_FLY_COMMAND="${HFC_FLY_COMMAND}")
  if(CMAKE_CROSSCOMPILING_EMULATOR)
    target_compile_definitions(${name} PRIVATE HFC_EMULATED)
  endif()
  add_dependencies(${name} hfc-fly)
  set(props LABELS ${label})
  if(NOT HFC_FLIGHT_ONLY)
    list(APPEND props FIXTURES_REQUIRED gainsets)
    add_dependencies(${name} hfc-design)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()

hfc_flight_test(test_flight slow ../allocation_counter.cpp test_gain_set_loader.cpp test_link_inputs.cpp test_formation_interface.cpp test_realtime_setup.cpp
  test_telemetry_log.cpp test_vehicle_stack.cpp test_scenarios.cpp test_plant_choice.cpp test_bounded_inputs.cpp test_vehicle_hardware.cpp test_fly_command_line.cpp)
hfc_flight_test(test_processes process test_processes.cpp)

# flight/ includes nothing outside its allow-list; the check itself refuses a
# sample that includes nlohmann and a design header, naming both.
add_test(NAME flight.include_allow_list
  COMMAND ${CMAKE_COMMAND} -DCHECK_DIR=${PROJECT_SOURCE_DIR}/flight -P ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.cmake)
add_test(NAME flight.include_allow_list.refuses_a_design_include
  COMMAND ${CMAKE_COMMAND} -DCHECK_DIR=${CMAKE_CURRENT_SOURCE_DIR}/include_check_sample -DMIN_FILES=1
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_includes.cmake)
set_tests_properties(flight.include_allow_list PROPERTIES LABELS fast)
set_tests_properties(flight.include_allow_list.refuses_a_design_include PROPERTIES LABELS fast
  PASS_REGULAR_EXPRESSION "not_onboard.hpp: #include <nlohmann/json.hpp>.*not_onboard.hpp: #include \"design/plant_model.hpp\"")

# The SIL plants alone (no gain set, no fixture): closed forms, the Jacobian at
# hover, servo and delay models, the rigid-body data file, the model's trim attitude.
add_executable(test_plant test_rigid_body.cpp test_airframe_trim.cpp)
set_target_properties(test_plant PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_include_directories(test_plant PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(test_plant PRIVATE hfc_flight GTest::gtest_main)
target_compile_definitions(test_plant PRIVATE HFC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(test_plant DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fast)

# Compares two telemetry logs as one flight (scripts/aarch64-check.sh): a tool, not a test.
add_executable(log_compare log_compare.cpp)
set_target_properties(log_compare PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(log_compare PRIVATE hfc_flight)

# The team's recipe (flight/README.md "Flying your airframe") flies: flight/examples/bench_board.cpp.
set(HFC_BOARD_COMMAND "$<TARGET_FILE:hfc-fly-bench-board>")
if(CMAKE_CROSSCOMPILING_EMULATOR)
  set(HFC_BOARD_COMMAND "${emulator} $<TARGET_FILE:hfc-fly-bench-board>")
endif()
add_test(NAME flight.bench_board COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/bench_board_test.sh "${HFC_BOARD_COMMAND}" "${HFC_FLY_COMMAND}"
  ${PROJECT_SOURCE_DIR}/data/scenarios/section54_line.json ${HFC_TEST_GAINSET_DIR}/flight_test_2d.json)
set_tests_properties(flight.bench_board PROPERTIES LABELS slow PASS_REGULAR_EXPRESSION "records equal to hfc-fly's")
if(NOT HFC_FLIGHT_ONLY)
  set_tests_properties(flight.bench_board PROPERTIES FIXTURES_REQUIRED gainsets)
endif()

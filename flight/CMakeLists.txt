# flight: the onboard runtime. It must never link Ipopt, NLopt or OpenCV: it
# uses Eigen, the Eigen-only formation geometry and the standard library.
add_library(hfc_flight gain_set.cpp airframe.cpp signal_map.cpp active_gain_set.cpp
  regulation_layer.cpp coordination_layer.cpp mission.cpp envelope_monitor.cpp hybrid_automaton.cpp
  formation_interface.cpp leader_playout.cpp vehicle_stack.cpp sil_plant.cpp sil_hardware.cpp linear_helicopter.cpp rigid_body.cpp rigid_body_helicopter.cpp telemetry_log.cpp vehicle_telemetry.cpp sil_scenario.cpp plant_comparison.cpp
  udp_link.cpp link_keys.cpp link_auth.cpp vehicle_process.cpp realtime_setup.cpp gain_set_judge.cpp gain_set_signature.cpp small_gain_box.cpp)
target_include_directories(hfc_flight PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hfc_flight PUBLIC Eigen3::Eigen hfc_common hfc_formation_geometry PRIVATE hfc_sodium)

# hfc-fly's command line as a library: a team's onboard program links it with its own VehicleHardware.
# Its parser is CLI11 (found at the top level); --version names the commit.
add_library(hfc_fly_command fly_command.cpp)
target_link_libraries(hfc_fly_command PUBLIC hfc_flight PRIVATE CLI11::CLI11)
target_compile_definitions(hfc_fly_command PRIVATE HFC_GIT_COMMIT="${HFC_GIT_COMMIT}")
add_executable(hfc-fly hfc_fly.cpp)
target_link_libraries(hfc-fly PRIVATE hfc_fly_command)

# The recipe of flight/README.md "Flying your airframe", built so that it keeps compiling and flying (tests/flight).
add_executable(hfc-fly-bench-board examples/bench_board.cpp)
target_link_libraries(hfc-fly-bench-board PRIVATE hfc_fly_command)

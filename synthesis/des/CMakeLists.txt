# Discrete-event systems: automata, composition, controllability, SupCon, the
# formation plant and supervisors, DOT/JSON export. No heavy dependencies (the
# flight module may link it for the supervisor stepper).
add_library(hfc_des automaton.cpp formation_supervisors.cpp multi_follower.cpp forced_pair_supervisor.cpp export.cpp decision_table.cpp)
target_include_directories(hfc_des PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hfc_des PUBLIC hfc_formation_geometry nlohmann_json::nlohmann_json)

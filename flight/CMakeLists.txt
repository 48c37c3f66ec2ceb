# flight: the onboard runtime. It must never link Ipopt, NLopt or OpenCV: it
# uses Eigen, the Eigen-only formation geometry and the standard library.
add_library(hfc_flight json.cpp sha256.cpp packed_array.cpp gain_set.cpp active_gain_set.cpp)
target_include_directories(hfc_flight PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hfc_flight PUBLIC Eigen3::Eigen hfc_formation_geometry)

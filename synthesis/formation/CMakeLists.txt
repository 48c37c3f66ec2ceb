# Formation geometry (Eigen only: the flight module links this part) and the
# design-time cell controllers and vertex optimisation (Ipopt, NLopt).
add_library(hfc_formation_geometry polar_partition.cpp spherical_partition.cpp cell_controllers.cpp
  formation_shape.cpp cell_separation.cpp acceleration_bound.cpp reconfiguration.cpp
  spherical_controllers.cpp)
target_include_directories(hfc_formation_geometry PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hfc_formation_geometry PUBLIC Eigen3::Eigen)

if(HFC_FLIGHT_ONLY)
  return()
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
add_library(hfc_formation vertex_optimiser.cpp)
target_link_libraries(hfc_formation PUBLIC hfc_formation_geometry PRIVATE PkgConfig::IPOPT NLopt::nlopt)

# synthesis: makes controllers (Riccati/H-infinity state feedback, feedforward,
# weight calibration). Depends on Eigen, LAPACK and NLopt.
add_library(hfc_synthesis
  lapack.cpp
  hamiltonian_eigenvalues.cpp
  state_space.cpp
  riccati.cpp
  hinf_state_feedback.cpp
  feedforward.cpp
  weight_calibration.cpp)
target_include_directories(hfc_synthesis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hfc_synthesis PUBLIC Eigen3::Eigen PRIVATE ${LAPACK_LIBRARIES} NLopt::nlopt)
add_subdirectory(formation)
add_subdirectory(des)

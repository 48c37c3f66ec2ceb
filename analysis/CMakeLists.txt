# analysis: judges controllers (frequency responses, exact H-infinity norm,
# characteristic loci and generalised Nyquist, tuning margins, time responses).
add_library(hfc_analysis
  frequency_response.cpp
  hinf_norm.cpp
  loops.cpp
  characteristic_loci.cpp
  gain_certificate.cpp
  stability_margins.cpp
  tuning_margin.cpp
  time_response.cpp
  formation_validator.cpp
  des_verification.cpp
  switch_blends.cpp
  reach_time.cpp
  obstacle_clearance.cpp
  hold_wind.cpp)
target_link_libraries(hfc_analysis PUBLIC hfc_synthesis hfc_formation_geometry hfc_des Threads::Threads)

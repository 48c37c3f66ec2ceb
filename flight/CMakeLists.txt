# flight: the onboard runtime. It must never link Ipopt, NLopt or OpenCV.
# So far: the supervisor stepper (header-only, standard library).
add_library(hfc_flight INTERFACE)
target_include_directories(hfc_flight INTERFACE ${PROJECT_SOURCE_DIR})

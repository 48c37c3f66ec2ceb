# common: the utilities the design tools and the onboard runtime share (strict
# JSON, SHA-256, base64 float arrays, whole-file reading, atomic writes, running a program). The
# standard library, POSIX and Eigen only: flight/ links it, so it must stay as light.
add_library(hfc_common json.cpp sha256.cpp packed_array.cpp atomic_write.cpp run_program.cpp)
target_include_directories(hfc_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hfc_common PUBLIC Eigen3::Eigen)

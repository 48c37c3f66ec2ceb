# The shared utilities' tests (common/): they link hfc_common alone (and
# nlohmann, the independent JSON reader the strict one is compared with), so
# they build in the flight-only configuration too.
find_package(GTest REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
include(GoogleTest)
add_executable(test_common test_json.cpp test_sha256.cpp test_atomic_write.cpp)
set_target_properties(test_common PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(test_common PRIVATE hfc_common nlohmann_json::nlohmann_json GTest::gtest_main)
gtest_discover_tests(test_common DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fast)

# common/ includes the standard library, POSIX, Eigen and itself only.
add_test(NAME common.include_allow_list
  COMMAND ${CMAKE_COMMAND} -DCHECK_DIR=${PROJECT_SOURCE_DIR}/common -DCOMPONENT=common -DMIN_FILES=5
          -P ${PROJECT_SOURCE_DIR}/tests/flight/check_includes.cmake)
set_tests_properties(common.include_allow_list PROPERTIES LABELS fast)

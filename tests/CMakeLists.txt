find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests and short physics regressions, one file per module.
set(PROTOGAL_TEST_SOURCES
  test_king.cpp)
add_executable(protogal_tests ${PROTOGAL_TEST_SOURCES})
target_link_libraries(protogal_tests PRIVATE protogal_sim protogal_ics GTest::gtest_main)
target_compile_definitions(protogal_tests PRIVATE PROTOGAL_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared")
gtest_discover_tests(protogal_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

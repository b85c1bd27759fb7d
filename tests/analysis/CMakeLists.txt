# Tests of lfdem_analysis (steady-state estimator, MSD slope, jamming fit): one executable.
file(GLOB LFDEM_ANALYSIS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(lfdem_analysis_tests ${LFDEM_ANALYSIS_TEST_SOURCES})
target_link_libraries(lfdem_analysis_tests PRIVATE lfdem_analysis GTest::gtest_main)
target_compile_options(lfdem_analysis_tests PRIVATE -Wall -Wextra)
gtest_discover_tests(lfdem_analysis_tests DISCOVERY_TIMEOUT 60)

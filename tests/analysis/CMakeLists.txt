# Unit tests of lfdem_analysis (pure functions on series).
add_executable(lfdem_stop_rule_tests ${CMAKE_CURRENT_SOURCE_DIR}/test_stop_rule.cpp)
target_link_libraries(lfdem_stop_rule_tests PRIVATE lfdem_analysis GTest::gtest_main)
gtest_discover_tests(lfdem_stop_rule_tests DISCOVERY_TIMEOUT 30)

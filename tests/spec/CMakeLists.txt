add_executable(lfdem_spec_tests ${CMAKE_CURRENT_SOURCE_DIR}/test_run_spec.cpp)
target_link_libraries(lfdem_spec_tests PRIVATE lfdem_spec GTest::gtest_main)
target_compile_definitions(lfdem_spec_tests PRIVATE
  LFDEM_SHARED_DIR="${LFDEM_SHARED_DIR}"
  LFDEM_SOURCE_DIR="${LFDEM_SOURCE_DIR}")
gtest_discover_tests(lfdem_spec_tests DISCOVERY_TIMEOUT 60)

add_executable(lfdem_spec_runs_tests ${CMAKE_CURRENT_SOURCE_DIR}/test_until_from_job.cpp)
target_link_libraries(lfdem_spec_runs_tests PRIVATE lfdem_spec GTest::gtest_main)
gtest_discover_tests(lfdem_spec_runs_tests DISCOVERY_TIMEOUT 60)

add_executable(lfdem_spec_hardening_tests ${CMAKE_CURRENT_SOURCE_DIR}/test_spec_hardening.cpp)
target_link_libraries(lfdem_spec_hardening_tests PRIVATE lfdem_spec GTest::gtest_main)
gtest_discover_tests(lfdem_spec_hardening_tests DISCOVERY_TIMEOUT 60)

add_executable(lfdem_spec_table_tests ${CMAKE_CURRENT_SOURCE_DIR}/test_spec_table.cpp)
target_link_libraries(lfdem_spec_table_tests PRIVATE lfdem_spec GTest::gtest_main)
target_compile_definitions(lfdem_spec_table_tests PRIVATE LFDEM_SOURCE_DIR="${LFDEM_SOURCE_DIR}")
gtest_discover_tests(lfdem_spec_table_tests DISCOVERY_TIMEOUT 60)

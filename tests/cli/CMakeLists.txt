# End-to-end tests of the real lfdem binary.
add_executable(lfdem_cli_tests ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.cpp)
target_link_libraries(lfdem_cli_tests PRIVATE lfdem_spec GTest::gtest_main)
target_compile_definitions(lfdem_cli_tests PRIVATE LFDEM_BINARY="$<TARGET_FILE:lfdem>")
add_dependencies(lfdem_cli_tests lfdem)
gtest_discover_tests(lfdem_cli_tests DISCOVERY_TIMEOUT 60)

# Tests of lfdemctl: units of its argument parsing and formatting, and the real binary against
# the real daemon (label "e2e"). The harness comes from tests/server.
if(NOT TARGET lfdemctl OR NOT TARGET lfdem_e2e_harness)
  return()
endif()

add_executable(client_unit_tests lfdemctl_unit_test.cpp lfdemctl_args_test.cpp)
target_link_libraries(client_unit_tests PRIVATE lfdemctl_lib lfdem_e2e_harness GTest::gtest_main)
add_dependencies(client_unit_tests lfdemd lfdemctl)
gtest_discover_tests(client_unit_tests DISCOVERY_TIMEOUT 30)

add_executable(client_e2e_tests lfdemctl_e2e_test.cpp)
target_link_libraries(client_e2e_tests PRIVATE lfdemctl_lib lfdem_e2e_harness GTest::gtest_main)
add_dependencies(client_e2e_tests lfdemd lfdemctl)
gtest_discover_tests(client_e2e_tests DISCOVERY_TIMEOUT 30
                     PROPERTIES LABELS e2e TIMEOUT 180)

add_executable(client_sweep_e2e_tests lfdemctl_sweep_e2e_test.cpp)
target_link_libraries(client_sweep_e2e_tests PRIVATE lfdemctl_lib lfdem_e2e_harness GTest::gtest_main)
add_dependencies(client_sweep_e2e_tests lfdemd lfdemctl lfdem)
gtest_discover_tests(client_sweep_e2e_tests DISCOVERY_TIMEOUT 30
                     PROPERTIES LABELS e2e TIMEOUT 180)

# The newcomer messages of issue 18, quoted, and the provenance of a daemon job's files.
add_executable(client_messages_e2e_tests lfdemctl_messages_e2e_test.cpp)
target_link_libraries(client_messages_e2e_tests PRIVATE lfdem_e2e_harness lfdem_store GTest::gtest_main)
add_dependencies(client_messages_e2e_tests lfdemd lfdemctl lfdem)
gtest_discover_tests(client_messages_e2e_tests DISCOVERY_TIMEOUT 30
                     PROPERTIES LABELS e2e TIMEOUT 180)

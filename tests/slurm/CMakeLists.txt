# End-to-end tests of lfdemd --executor slurm against a one-node Slurm started from Debian's
# slurm-wlm and munge (start-slurm.sh). Label "slurm"; one at a time (they share the ports).
if(NOT TARGET lfdem_e2e_harness)
  return()
endif()
add_executable(slurm_e2e_tests slurm_e2e_test.cpp)
target_link_libraries(slurm_e2e_tests PRIVATE lfdem_e2e_harness GTest::gtest_main)
target_compile_definitions(slurm_e2e_tests PRIVATE
                           LFDEM_SLURM_SCRIPTS="${CMAKE_CURRENT_SOURCE_DIR}")
add_dependencies(slurm_e2e_tests lfdemd lfdem)
gtest_discover_tests(slurm_e2e_tests DISCOVERY_TIMEOUT 30
                     PROPERTIES LABELS slurm TIMEOUT 900 RESOURCE_LOCK slurm_cluster
                                ENVIRONMENT "OMP_THREAD_LIMIT=1;OPENBLAS_NUM_THREADS=1")

# The Slurm tools' output parsers live in server/src/parse (lfdem_server_parse): this binary
# links that room alone, which keeps it free of HTTP, SQLite and HDF5.
add_executable(slurm_commands_tests slurm_commands_test.cpp)
target_link_libraries(slurm_commands_tests PRIVATE lfdem_server_parse GTest::gtest_main)
gtest_discover_tests(slurm_commands_tests DISCOVERY_TIMEOUT 30)

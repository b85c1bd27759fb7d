# End-to-end tests of the real lfdem binary and the command lines of the engine benchmarks.
add_executable(lfdem_cli_tests ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.cpp
                               ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_microstructure.cpp
                               ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_flags.cpp
                               ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_provenance.cpp)
target_link_libraries(lfdem_cli_tests PRIVATE lfdem_spec lfdem_store GTest::gtest_main)
target_compile_definitions(lfdem_cli_tests PRIVATE LFDEM_BINARY="$<TARGET_FILE:lfdem>"
  LFDEM_BENCH_BINARY="$<TARGET_FILE:lfdem_bench>"
  LFDEM_FLOW_CURVE_BINARY="$<TARGET_FILE:lfdem_flow_curve>"
  LFDEM_CORES_BINARY="$<TARGET_FILE:lfdem_cores>")
add_dependencies(lfdem_cli_tests lfdem lfdem_bench lfdem_flow_curve lfdem_cores)
gtest_discover_tests(lfdem_cli_tests DISCOVERY_TIMEOUT 60)

# The snapshot files read back by readers nobody here wrote: Debian's python3-ase, python3-gsd
# and python3-h5py (deploy/install-deps.sh), so Debian's python3 and not a pyenv one on PATH.
find_program(LFDEM_READERS_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)
add_test(NAME Readers.AseGsdH5pyReadTheSnapshotFiles
         COMMAND ${LFDEM_READERS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/readers_test.py
                 $<TARGET_FILE:lfdem> ${LFDEM_SOURCE_DIR}/examples/to_gsd.py
                 ${CMAKE_CURRENT_BINARY_DIR}/readers_test_work)
set_tests_properties(Readers.AseGsdH5pyReadTheSnapshotFiles PROPERTIES TIMEOUT 300 LABELS readers)

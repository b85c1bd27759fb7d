# Tests of lfdemd: unit tests of its pieces, and end-to-end tests that run the real binary as a
# child process on a loopback port (label "e2e").
if(NOT TARGET lfdemd)
  return()
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(LFDEM_TEST_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(lfdem_e2e_harness STATIC harness.cpp)
target_include_directories(lfdem_e2e_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lfdem_e2e_harness PUBLIC lfdem_spec lfdem_engine PkgConfig::LFDEM_TEST_HTTPLIB
                                               nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(lfdem_e2e_harness PUBLIC LFDEMD_PATH="$<TARGET_FILE:lfdemd>")
if(TARGET lfdem)
  target_compile_definitions(lfdem_e2e_harness PUBLIC LFDEM_PATH="$<TARGET_FILE:lfdem>")
endif()
if(TARGET lfdemctl)
  target_compile_definitions(lfdem_e2e_harness PUBLIC LFDEMCTL_PATH="$<TARGET_FILE:lfdemctl>")
endif()

add_executable(server_unit_tests server_unit_test.cpp)
target_link_libraries(server_unit_tests PRIVATE lfdem_server_lib lfdem_e2e_harness GTest::gtest_main)
gtest_discover_tests(server_unit_tests DISCOVERY_TIMEOUT 30)

# lfdemd's command line (CLI11): help, every bad value naming its flag, the exit statuses.
add_executable(server_options_tests options_test.cpp)
target_link_libraries(server_options_tests PRIVATE lfdem_server_lib lfdem_e2e_harness GTest::gtest_main)
add_dependencies(server_options_tests lfdemd)
gtest_discover_tests(server_options_tests DISCOVERY_TIMEOUT 30)

# The connection guard in-process (its header is internal to server/src/http), linked with the
# http room alone: the HTTP edge needs nothing of jobs, SQLite or the engine's runs.
add_executable(server_connection_guard_tests connection_guard_test.cpp)
target_link_libraries(server_connection_guard_tests PRIVATE lfdem_server_http GTest::gtest_main)
target_include_directories(server_connection_guard_tests PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
gtest_discover_tests(server_connection_guard_tests DISCOVERY_TIMEOUT 30)

add_executable(server_from_job_tests from_job_unit_test.cpp)
target_link_libraries(server_from_job_tests PRIVATE lfdem_server_lib lfdem_e2e_harness GTest::gtest_main)
gtest_discover_tests(server_from_job_tests DISCOVERY_TIMEOUT 30)

foreach(suite e2e_jobs e2e_crash e2e_control e2e_runs e2e_analysis e2e_sweeps e2e_chains e2e_studies e2e_hostile_input
              e2e_stuck_runs
              e2e_http_limits e2e_http_framing e2e_slow_clients e2e_routes e2e_job_files
              e2e_structure)
  add_executable(server_${suite}_tests ${suite}_test.cpp)
  target_link_libraries(server_${suite}_tests PRIVATE lfdem_e2e_harness GTest::gtest_main)
  add_dependencies(server_${suite}_tests lfdemd lfdem)
  gtest_discover_tests(server_${suite}_tests DISCOVERY_TIMEOUT 30
                       PROPERTIES LABELS e2e TIMEOUT 180)
endforeach()
# The structure test reads the served frames back with Debian's python3-ase.
target_compile_definitions(server_e2e_structure_tests PRIVATE
                           LFDEM_READ_FRAMES_ASE="${CMAKE_CURRENT_SOURCE_DIR}/read_frames_ase.py")
# The crash test and the files test read a job's snapshot files with the store's own readers.
target_link_libraries(server_e2e_crash_tests PRIVATE lfdem_store)
target_link_libraries(server_e2e_job_files_tests PRIVATE lfdem_store)
# e2e_routes walks route_table() (lfdem_server_lib) and talks https with httplib's OpenSSL build.
target_link_libraries(server_e2e_routes_tests PRIVATE lfdem_server_lib)

# The route lists outside the code (server/README.md) against route_table().
add_executable(server_route_docs_tests route_docs_test.cpp contract_test.cpp)
target_link_libraries(server_route_docs_tests PRIVATE lfdem_server_lib GTest::gtest_main)
target_compile_definitions(server_route_docs_tests PRIVATE LFDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           LFDEM_PROJECT_VERSION="${PROJECT_VERSION}")
gtest_discover_tests(server_route_docs_tests DISCOVERY_TIMEOUT 30)

# redocly lint of the OpenAPI document (label "lint"; installs @redocly/cli into the build tree).
add_executable(openapi_dump openapi_dump.cpp)
target_link_libraries(openapi_dump PRIVATE lfdem_server_lib)
add_test(NAME openapi_lint
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/lint_openapi.sh $<TARGET_FILE:openapi_dump>
                 ${CMAKE_CURRENT_BINARY_DIR}/lint)
set_tests_properties(openapi_lint PROPERTIES LABELS lint SKIP_RETURN_CODE 77 TIMEOUT 600)

# The plan of a chained sweep (sweep_body.hpp is internal to server/src).
add_executable(server_sweep_chain_tests sweep_chain_unit_test.cpp)
target_link_libraries(server_sweep_chain_tests PRIVATE lfdem_server_parse GTest::gtest_main)
target_include_directories(server_sweep_chain_tests PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
gtest_discover_tests(server_sweep_chain_tests DISCOVERY_TIMEOUT 30)

# The study service in-process on a real store (study_body.hpp is internal to server/src).
add_executable(server_study_unit_tests study_unit_test.cpp)
target_link_libraries(server_study_unit_tests PRIVATE lfdem_server_lib lfdem_e2e_harness GTest::gtest_main)
target_include_directories(server_study_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
gtest_discover_tests(server_study_unit_tests DISCOVERY_TIMEOUT 30)
# The study test drives lfdemctl study show / list / jamming too.
if(TARGET lfdemctl)
  add_dependencies(server_e2e_studies_tests lfdemctl)
endif()

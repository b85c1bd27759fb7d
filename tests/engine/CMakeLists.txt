# Engine unit tests: every tests/engine/*.cpp goes into one executable.
file(GLOB LFDEM_ENGINE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(lfdem_engine_tests ${LFDEM_ENGINE_TEST_SOURCES})
target_link_libraries(lfdem_engine_tests PRIVATE lfdem_engine lfdem_cholmod GTest::gtest_main)
# White-box tests of the internal units (pair laws, assembly, solvers).
target_include_directories(lfdem_engine_tests PRIVATE ${LFDEM_SOURCE_DIR}/engine/src)
target_compile_definitions(lfdem_engine_tests PRIVATE
  LFDEM_SHARED_DIR="${LFDEM_SHARED_DIR}"
  LFDEM_SOURCE_DIR="${LFDEM_SOURCE_DIR}")
gtest_discover_tests(lfdem_engine_tests DISCOVERY_TIMEOUT 60)

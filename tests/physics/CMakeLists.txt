# Whole-run physics checks: the reference code's regression case and exact continuation.
file(GLOB LFDEM_PHYSICS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(lfdem_physics_tests ${LFDEM_PHYSICS_TEST_SOURCES})
target_link_libraries(lfdem_physics_tests PRIVATE lfdem_spec lfdem_engine GTest::gtest_main Threads::Threads)
target_compile_definitions(lfdem_physics_tests PRIVATE
  LFDEM_SHARED_DIR="${LFDEM_SHARED_DIR}"
  LFDEM_SOURCE_DIR="${LFDEM_SOURCE_DIR}")
gtest_discover_tests(lfdem_physics_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS physics)

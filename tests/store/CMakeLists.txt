file(GLOB LFDEM_STORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(lfdem_store_tests ${LFDEM_STORE_TEST_SOURCES})
find_package(SQLite3 REQUIRED)  # sweep_store_test builds a version-1 database by hand
target_link_libraries(lfdem_store_tests PRIVATE lfdem_store GTest::gtest_main Threads::Threads
                                                SQLite::SQLite3)
find_program(LFDEM_H5DUMP h5dump)
target_compile_definitions(lfdem_store_tests PRIVATE
  LFDEM_H5DUMP="$<IF:$<BOOL:${LFDEM_H5DUMP}>,${LFDEM_H5DUMP},>")
gtest_discover_tests(lfdem_store_tests DISCOVERY_TIMEOUT 60)

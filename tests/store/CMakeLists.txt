file(GLOB LFDEM_STORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(lfdem_store_tests ${LFDEM_STORE_TEST_SOURCES})
find_package(SQLite3 REQUIRED)  # sweep_store_test builds a version-1 database by hand
target_link_libraries(lfdem_store_tests PRIVATE lfdem_store GTest::gtest_main Threads::Threads
                                                SQLite::SQLite3)
# checkpoint_header_test reads the internal checkpoint_header.hpp and a pre-header file in data/.
target_include_directories(lfdem_store_tests PRIVATE ${LFDEM_SOURCE_DIR}/store/src)
find_program(LFDEM_H5DUMP h5dump)
# Debian's python3 (python3-h5py), not a pyenv one earlier on PATH.
find_program(LFDEM_STORE_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
target_compile_definitions(lfdem_store_tests PRIVATE
  LFDEM_H5DUMP="$<IF:$<BOOL:${LFDEM_H5DUMP}>,${LFDEM_H5DUMP},>"
  LFDEM_SYSTEM_PYTHON="$<IF:$<BOOL:${LFDEM_STORE_PYTHON}>,${LFDEM_STORE_PYTHON},>"
  LFDEM_STORE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  LFDEM_SOURCE_DIR="${LFDEM_SOURCE_DIR}")
gtest_discover_tests(lfdem_store_tests DISCOVERY_TIMEOUT 60)

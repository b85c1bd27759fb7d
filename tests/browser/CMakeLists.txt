# The dashboard in headless Chromium against a real lfdemd (label "browser", in the default
# suite). Needs Debian's chromium (deploy/install-deps.sh).
if(NOT TARGET lfdemd OR NOT TARGET lfdem_e2e_harness)
  return()
endif()
find_program(LFDEM_CHROMIUM chromium)
if(NOT LFDEM_CHROMIUM)
  message(FATAL_ERROR "chromium not found: the browser tests need Debian's chromium "
                      "(deploy/install-deps.sh)")
endif()

# The small real sweep shared with tests/examples.
add_library(lfdem_sweep_fixture STATIC small_sweep.cpp)
target_include_directories(lfdem_sweep_fixture PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(lfdem_sweep_fixture PUBLIC lfdem_e2e_harness GTest::gtest)

add_executable(browser_tests dashboard_test.cpp dashboard_panels_test.cpp chromium.cpp)
target_link_libraries(browser_tests PRIVATE lfdem_sweep_fixture GTest::gtest_main)
target_compile_definitions(browser_tests PRIVATE LFDEM_CHROMIUM_PATH="${LFDEM_CHROMIUM}"
                                                 LFDEM_CHARTJS_PATH="${LFDEM_CHARTJS}"
                                                 LFDEM_WEB_DIR="${PROJECT_SOURCE_DIR}/server/web")
add_dependencies(browser_tests lfdemd)
gtest_discover_tests(browser_tests DISCOVERY_TIMEOUT 30 PROPERTIES LABELS browser TIMEOUT 300)

# Proves tests/shared_data.hpp: a test that needs ../shared skips where it is absent, and fails
# when CI is set. Runs BIN (a GoogleTest binary) on FILTER with LFDEM_SHARED_DIR pointing at a
# directory that does not exist, once without CI and once with CI=1.
#   cmake -DBIN=... -DFILTER=... -DMISSING=... -P shared_data_check.cmake
foreach(var BIN FILTER MISSING)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "shared_data_check: -D${var}=... is required")
  endif()
endforeach()
if(EXISTS "${MISSING}")
  message(FATAL_ERROR "shared_data_check: ${MISSING} exists; it must not")
endif()

execute_process(
  COMMAND ${CMAKE_COMMAND} -E env --unset=CI LFDEM_SHARED_DIR=${MISSING} ${BIN} --gtest_filter=${FILTER}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT rc EQUAL 0 OR NOT out MATCHES "SKIPPED")
  message(FATAL_ERROR "without CI the test must skip (exit 0, SKIPPED); got exit ${rc}:\n${out}")
endif()

execute_process(
  COMMAND ${CMAKE_COMMAND} -E env CI=1 LFDEM_SHARED_DIR=${MISSING} ${BIN} --gtest_filter=${FILTER}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(rc EQUAL 0 OR NOT out MATCHES "FAILED" OR NOT out MATCHES "CI is set")
  message(FATAL_ERROR "with CI=1 the test must fail naming CI; got exit ${rc}:\n${out}")
endif()
message(STATUS "skips without CI, fails with CI=1: ${FILTER}")

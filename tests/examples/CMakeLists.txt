# examples/flow_curve.py run by Debian's python3 (h5py, matplotlib) on a real sweep's table and
# a real job's results.h5, made by a real lfdemd (label "examples", in the default suite).
if(NOT TARGET lfdem_sweep_fixture)
  return()
endif()
# Debian's python3, not a pyenv one earlier on PATH: h5py and matplotlib are Debian packages.
find_program(LFDEM_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH REQUIRED)

add_executable(examples_tests flow_curve_test.cpp)
target_link_libraries(examples_tests PRIVATE lfdem_sweep_fixture GTest::gtest_main)
target_compile_definitions(examples_tests PRIVATE
  LFDEM_PYTHON="${LFDEM_SYSTEM_PYTHON}"
  LFDEM_FLOW_CURVE_PY="${LFDEM_SOURCE_DIR}/examples/flow_curve.py")
add_dependencies(examples_tests lfdemd)
gtest_discover_tests(examples_tests DISCOVERY_TIMEOUT 30 PROPERTIES LABELS examples TIMEOUT 300)

# The Python client (client/python) and the notebook (examples/flow_curve.ipynb) against real
# lfdemds on loopback, through tests/python/run.sh: skipped (exit 77, the Debian package named)
# where python3-pytest or jupyter-nbconvert is missing, failed there when CI is set.
if(NOT TARGET lfdemd)
  return()
endif()
add_test(NAME PythonClient.Pytest
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run.sh pytest ${LFDEM_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/pytest $<TARGET_FILE:lfdemd>)
add_test(NAME PythonClient.Notebook
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run.sh notebook ${LFDEM_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/notebook $<TARGET_FILE:lfdemd>)
add_test(NAME PythonClient.ReadmeInstall
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run.sh readme-install ${LFDEM_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/readme-install)
set_tests_properties(PythonClient.ReadmeInstall PROPERTIES LABELS "python" SKIP_RETURN_CODE 77
                     TIMEOUT 300)
set_tests_properties(PythonClient.Pytest PythonClient.Notebook PROPERTIES
                     LABELS "e2e;python" SKIP_RETURN_CODE 77 TIMEOUT 600
                     ENVIRONMENT "LFDEM_PROJECT_VERSION=${PROJECT_VERSION}")

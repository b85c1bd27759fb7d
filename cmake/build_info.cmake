# Writes lfdem/build_info.hpp from build_info.hpp.in, run at every build (the lfdem_build_info_gen
# target) so that the code version follows the checkout, not the last configure. configure_file
# leaves the header untouched when its text is unchanged, so an unchanged checkout rebuilds
# nothing. Inputs (-D): SOURCE_DIR, OUTPUT, PROJECT_VERSION, CMAKE_BUILD_TYPE,
# CMAKE_CXX_COMPILER_ID, CMAKE_CXX_COMPILER_VERSION, GIT_EXECUTABLE (may be empty).
set(LFDEM_GIT_DESCRIBE "")
if(GIT_EXECUTABLE)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty
                  WORKING_DIRECTORY ${SOURCE_DIR}
                  OUTPUT_VARIABLE LFDEM_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE
                  RESULT_VARIABLE LFDEM_GIT_RC ERROR_QUIET)
  if(NOT LFDEM_GIT_RC EQUAL 0)
    set(LFDEM_GIT_DESCRIBE "")
  endif()
endif()
if(LFDEM_GIT_DESCRIBE STREQUAL "")
  set(LFDEM_CODE_VERSION "${PROJECT_VERSION}")
else()
  set(LFDEM_CODE_VERSION "${PROJECT_VERSION}+${LFDEM_GIT_DESCRIBE}")
endif()
configure_file(${SOURCE_DIR}/cmake/build_info.hpp.in ${OUTPUT} @ONLY)

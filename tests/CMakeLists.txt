find_package(GTest REQUIRED)
include(GoogleTest)
# Each area owns tests/<area>/CMakeLists.txt.
foreach(area engine analysis physics spec cli store server slurm client python browser examples soak)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

# The tests that read ../shared skip where it is absent and fail when CI is set
# (tests/shared_data.hpp); this runs one of each binary that has them against a missing directory.
foreach(check "lfdem_spec_tests;RunSpec.ReferenceRegressionSpecParses"
              "lfdem_engine_tests;TextFormat.ReadsTheReferenceFile"
              "lfdem_physics_tests;ReferenceCheck.Stress5MatchesTheReferenceCode")
  list(GET check 0 bin)
  list(GET check 1 filter)
  add_test(NAME SharedData.CiFailsWhereSharedIsMissing.${bin}
           COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:${bin}> -DFILTER=${filter}
                   -DMISSING=${CMAKE_CURRENT_BINARY_DIR}/no-such-shared-dir
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/shared_data_check.cmake)
endforeach()

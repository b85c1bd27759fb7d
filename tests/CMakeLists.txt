find_package(GTest REQUIRED)
include(GoogleTest)
# Each area owns tests/<area>/CMakeLists.txt.
foreach(area engine analysis physics spec cli store server slurm client browser examples)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

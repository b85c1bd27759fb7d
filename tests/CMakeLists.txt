find_package(GTest REQUIRED)
include(GoogleTest)
# Each area owns tests/<area>/CMakeLists.txt.
foreach(area engine analysis physics spec cli store server client browser examples soak)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

# The physics engine links only Eigen, CHOLMOD (with the BLAS and LAPACK under it) and the
# standard library.
file(GLOB LFDEM_ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(lfdem_engine STATIC ${LFDEM_ENGINE_SOURCES})
target_include_directories(lfdem_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                        PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lfdem_engine PUBLIC Eigen3::Eigen lfdem_text PRIVATE lfdem_cholmod)
target_compile_options(lfdem_engine PRIVATE -Wall -Wextra)
# The single-precision factor's kernels vectorise their reductions with `omp simd` (no OpenMP
# runtime involved).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/float_factor.cpp PROPERTIES
                            COMPILE_OPTIONS -fopenmp-simd)
set_target_properties(lfdem_engine PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Statistics and fits over series, shared by the commands and the daemon.
add_subdirectory(analysis)

# Run-spec parsing (JSON -> typed config), shared by the lfdem command and the daemon.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/spec/CMakeLists.txt)
  add_subdirectory(spec)
endif()
add_subdirectory(bench)

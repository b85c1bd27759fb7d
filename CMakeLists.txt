cmake_minimum_required(VERSION 3.20)
project(lfdem VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# The three user-facing binaries land directly under the build directory.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

option(LFDEM_BUILD_TESTS "Build the GoogleTest suite" ON)
# libFuzzer targets under fuzz/ (clang only; fuzz/run.sh configures a separate build with it).
option(LFDEM_BUILD_FUZZ "Build the libFuzzer targets with address/undefined sanitizers" OFF)
if(LFDEM_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LFDEM_BUILD_FUZZ needs clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
# The command lines of lfdem, lfdemd, lfdemctl and the benchmarks (header-only, Debian libcli11-dev).
find_package(CLI11 2.1 REQUIRED)

# SuiteSparse on Debian ships no CMake package for CHOLMOD: find it by hand.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_library(SUITESPARSE_CONFIG_LIBRARY suitesparseconfig REQUIRED)
add_library(lfdem_cholmod INTERFACE)
target_include_directories(lfdem_cholmod SYSTEM INTERFACE ${CHOLMOD_INCLUDE_DIR})
# The engine's single-precision factorisation calls BLAS and LAPACK itself (the same ones
# CHOLMOD uses: Debian's liblapack-dev and libblas-dev, which libsuitesparse-dev depends on).
find_package(LAPACK REQUIRED)
target_link_libraries(lfdem_cholmod INTERFACE ${CHOLMOD_LIBRARY} ${SUITESPARSE_CONFIG_LIBRARY}
                                              ${LAPACK_LIBRARIES})

set(LFDEM_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# The code version, written once for every binary (lfdem_build_info: lfdem/build_info.hpp):
# `git describe --always --dirty` at build time (cmake/build_info.cmake, run by every build),
# else the release number alone.
find_package(Git QUIET)
set(LFDEM_BUILD_INFO_HEADER ${CMAKE_BINARY_DIR}/generated/lfdem/build_info.hpp)
set(LFDEM_BUILD_INFO_ARGS
    -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DOUTPUT=${LFDEM_BUILD_INFO_HEADER}
    -DPROJECT_VERSION=${PROJECT_VERSION} -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE}
    -DCMAKE_CXX_COMPILER_ID=${CMAKE_CXX_COMPILER_ID}
    -DCMAKE_CXX_COMPILER_VERSION=${CMAKE_CXX_COMPILER_VERSION} -DGIT_EXECUTABLE=${GIT_EXECUTABLE})
# Once now, so that the header exists for the first build's dependency scan.
execute_process(COMMAND ${CMAKE_COMMAND} ${LFDEM_BUILD_INFO_ARGS} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/build_info.cmake)
add_custom_target(lfdem_build_info_gen
                  COMMAND ${CMAKE_COMMAND} ${LFDEM_BUILD_INFO_ARGS} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/build_info.cmake
                  BYPRODUCTS ${LFDEM_BUILD_INFO_HEADER}
                  COMMENT "code version for lfdem/build_info.hpp")
add_library(lfdem_build_info INTERFACE)
target_include_directories(lfdem_build_info INTERFACE ${CMAKE_BINARY_DIR}/generated)
add_dependencies(lfdem_build_info lfdem_build_info_gen)
# The shared reference data sit beside the checkout; tests that need them skip when absent.
get_filename_component(LFDEM_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" ABSOLUTE)

add_subdirectory(common)
add_subdirectory(engine)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/store/CMakeLists.txt)
  add_subdirectory(store)
endif()
# The run driver (one run from spec to end, for lfdemd, `lfdem worker` and `lfdem run`) and the
# lfdem command, which link the store: above store/, below its callers.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/driver/CMakeLists.txt)
  add_subdirectory(driver)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/server/CMakeLists.txt)
  add_subdirectory(server)
endif()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/client/CMakeLists.txt)
  add_subdirectory(client)
endif()
if(LFDEM_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

if(LFDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

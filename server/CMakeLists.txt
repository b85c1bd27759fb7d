# lfdemd: the job daemon. The logic lives in lfdem_server_lib so tests can run it in-process;
# the executable is a thin main around it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LFDEM_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

if(NOT TARGET lfdem_store OR NOT TARGET lfdem_spec)
  message(STATUS "server: lfdem_store or lfdem_spec not available yet; lfdemd skipped")
  return()
endif()

add_library(lfdem_server_lib STATIC
  src/analysis_routes.cpp
  src/analysis_service.cpp
  src/control_board.cpp
  src/daemon.cpp
  src/event_route.cpp
  src/from_job.cpp
  src/job_documents.cpp
  src/job_runner.cpp
  src/job_service.cpp
  src/metrics.cpp
  src/openapi.cpp
  src/options.cpp
  src/problem.cpp
  src/result_quantities.cpp
  src/routes.cpp
  src/service_routes.cpp
  src/spec_bridge.cpp
  src/sweep_grid.cpp
  src/sweep_jamming.cpp
  src/sweep_openapi.cpp
  src/sweep_routes.cpp
  src/sweep_service.cpp
  src/sweep_table.cpp
  src/stopping.cpp
  src/worker_pool.cpp)
target_include_directories(lfdem_server_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                            PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lfdem_server_lib
  PUBLIC lfdem_store lfdem_spec lfdem_engine lfdem_analysis nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PkgConfig::LFDEM_HTTPLIB)
target_compile_definitions(lfdem_server_lib PRIVATE LFDEM_VERSION="${PROJECT_VERSION}")
target_compile_options(lfdem_server_lib PRIVATE -Wall -Wextra)

add_executable(lfdemd src/main.cpp)
target_link_libraries(lfdemd PRIVATE lfdem_server_lib)
target_compile_options(lfdemd PRIVATE -Wall -Wextra)

# Load test of GET /v1/jobs/{id} against a running lfdemd on loopback.
add_executable(lfdemd_loadtest tools/loadtest.cpp)
target_link_libraries(lfdemd_loadtest PRIVATE PkgConfig::LFDEM_HTTPLIB nlohmann_json::nlohmann_json
                                              Threads::Threads)
target_compile_options(lfdemd_loadtest PRIVATE -Wall -Wextra)

# lfdemd: the job daemon. The logic lives in lfdem_server_lib so tests can run it in-process;
# the executable is a thin main around it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LFDEM_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# The connection guard (src/connection_stream.cpp) drives TLS connections with OpenSSL itself;
# libssl-dev comes with libcpp-httplib-dev.
find_package(OpenSSL REQUIRED)

if(NOT TARGET lfdem_store OR NOT TARGET lfdem_spec)
  message(STATUS "server: lfdem_store or lfdem_spec not available yet; lfdemd skipped")
  return()
endif()

# The dashboard (server/web/ plus Debian's Chart.js, libjs-chart.js) is embedded into the
# binary as generated C++: lfdemd serves it with no run-time path and nothing is fetched
# from elsewhere. LFDEM_WEB_FILES is the one list of the files; the URL name is the file name.
find_file(LFDEM_CHARTJS chart.min.js PATHS /usr/share/javascript/chart.js NO_DEFAULT_PATH)
if(NOT LFDEM_CHARTJS)
  message(FATAL_ERROR "Chart.js not found: install Debian's libjs-chart.js "
                      "(deploy/install-deps.sh)")
endif()
set(LFDEM_WEB_DIR ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(LFDEM_WEB_FILES index.html style.css lfdem.js particles.js jobs.js sweeps.js studies.js)
# The pages' scripts in load order (index.html gets its script tags from this list): lfdem.js
# first, so that its error hook sees a failure in any later script; Chart.js before the pages;
# particles.js (the job page's particle view) before jobs.js, which mounts it.
set(LFDEM_WEB_SCRIPTS lfdem.js chart.js particles.js jobs.js sweeps.js studies.js)
string(REPLACE ";" "|" LFDEM_WEB_SCRIPTS_ARG "${LFDEM_WEB_SCRIPTS}")
set(LFDEM_WEB_ASSETS "chart.js=${LFDEM_CHARTJS}")
set(LFDEM_WEB_DEPENDS ${LFDEM_CHARTJS} ${LFDEM_WEB_DIR}/embed.cmake)
foreach(f ${LFDEM_WEB_FILES})
  list(APPEND LFDEM_WEB_ASSETS "${f}=${LFDEM_WEB_DIR}/${f}")
  list(APPEND LFDEM_WEB_DEPENDS ${LFDEM_WEB_DIR}/${f})
endforeach()
set(LFDEM_WEB_ASSETS_CPP ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
string(REPLACE ";" "|" LFDEM_WEB_ASSETS_ARG "${LFDEM_WEB_ASSETS}")
add_custom_command(
  OUTPUT ${LFDEM_WEB_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${LFDEM_WEB_ASSETS_CPP} "-DASSETS=${LFDEM_WEB_ASSETS_ARG}"
          "-DSCRIPTS=${LFDEM_WEB_SCRIPTS_ARG}" -P ${LFDEM_WEB_DIR}/embed.cmake
  DEPENDS ${LFDEM_WEB_DEPENDS}
  COMMENT "Embedding the dashboard into lfdemd"
  VERBATIM)

# server/src is grouped by concern (ARCHITECTURE.md, "lfdemd's rooms"). Two rooms are targets of
# their own because the direction of their dependencies matters:
#   parse/  lfdem_server_parse: request bodies and the Slurm tools' output, with no HTTP, no
#           SQLite and no HDF5 (it links the store's plain records only), so the fuzz targets
#           (fuzz/) link just this;
#   http/   lfdem_server_http: the connection guard, framing, stream and pool over cpp-httplib
#           and OpenSSL, knowing nothing of jobs.
# The other rooms (api/, jobs/, sweeps/, executors/, analysis/, daemon/) are lfdem_server_lib.
# Private headers are included by their room: "parse/sweep_body.hpp", "http/connection_guard.hpp".
add_library(lfdem_server_parse STATIC
  src/parse/problem.cpp
  src/parse/slurm_commands.cpp
  src/parse/spec_bridge.cpp
  src/parse/sweep_body.cpp
  src/parse/study_body.cpp
  src/parse/sweep_grid.cpp)
target_include_directories(lfdem_server_parse PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                              PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lfdem_server_parse
  PUBLIC lfdem_store_records lfdem_spec lfdem_engine lfdem_analysis nlohmann_json::nlohmann_json)
target_compile_options(lfdem_server_parse PRIVATE -Wall -Wextra)

add_library(lfdem_server_http STATIC
  src/http/connection_framing.cpp
  src/http/connection_guard.cpp
  src/http/connection_pool.cpp
  src/http/connection_stream.cpp)
target_include_directories(lfdem_server_http PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lfdem_server_http
  PUBLIC lfdem_server_parse PkgConfig::LFDEM_HTTPLIB Threads::Threads
  PRIVATE OpenSSL::SSL)
target_compile_options(lfdem_server_http PRIVATE -Wall -Wextra)

add_library(lfdem_server_lib STATIC
  src/analysis/analysis_service.cpp
  src/analysis/structure_service.cpp
  src/api/analysis_routes.cpp
  src/api/contract.cpp
  src/api/event_route.cpp
  src/api/openapi.cpp
  src/api/routes.cpp
  src/api/routes_guard.cpp
  src/api/routes_table.cpp
  src/api/service_routes.cpp
  src/api/structure_routes.cpp
  src/api/study_routes.cpp
  src/api/sweep_openapi.cpp
  src/api/sweep_routes.cpp
  src/api/web_routes.cpp
  src/daemon/daemon.cpp
  src/daemon/http_settings.cpp
  src/daemon/metrics.cpp
  src/daemon/options.cpp
  src/executors/job_runner.cpp
  src/executors/local_executor.cpp
  src/executors/slurm_executor.cpp
  src/executors/worker_pool.cpp
  src/jobs/control_board.cpp
  src/jobs/from_job.cpp
  src/jobs/job_documents.cpp
  src/jobs/job_service.cpp
  src/jobs/result_quantities.cpp
  src/jobs/stopping.cpp
  src/sweeps/sweep_chain.cpp
  src/sweeps/sweep_jamming.cpp
  src/sweeps/sweep_service.cpp
  src/sweeps/sweep_table.cpp
  src/studies/study_runs.cpp
  src/studies/study_service.cpp
  ${LFDEM_WEB_ASSETS_CPP})
target_include_directories(lfdem_server_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                            PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lfdem_server_lib
  PUBLIC lfdem_server_parse lfdem_server_http lfdem_driver lfdem_store lfdem_spec lfdem_engine
         lfdem_analysis nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE PkgConfig::LFDEM_HTTPLIB CLI11::CLI11 OpenSSL::SSL)
target_link_libraries(lfdem_server_lib PRIVATE lfdem_build_info)
target_compile_options(lfdem_server_lib PRIVATE -Wall -Wextra)

add_executable(lfdemd src/daemon/main.cpp)
target_link_libraries(lfdemd PRIVATE lfdem_server_lib)
target_compile_options(lfdemd PRIVATE -Wall -Wextra)

# Load test of GET /v1/jobs/{id} against a running lfdemd on loopback.
add_executable(lfdemd_loadtest tools/loadtest.cpp)
target_link_libraries(lfdemd_loadtest PRIVATE PkgConfig::LFDEM_HTTPLIB nlohmann_json::nlohmann_json CLI11::CLI11
                                              Threads::Threads)
target_compile_options(lfdemd_loadtest PRIVATE -Wall -Wextra)

# The API contract (include/lfdem/server/contract.hpp) written at build time for the clients:
# contract.json, and lfdem_contract.hpp that lfdemctl compiles against (client/CMakeLists.txt).
add_executable(lfdemd_contract tools/contract_gen.cpp)
target_link_libraries(lfdemd_contract PRIVATE lfdem_server_lib)
target_compile_options(lfdemd_contract PRIVATE -Wall -Wextra)
set(LFDEM_CONTRACT_DIR ${CMAKE_BINARY_DIR}/generated/contract CACHE INTERNAL "")
add_custom_command(
  OUTPUT ${LFDEM_CONTRACT_DIR}/contract.json ${LFDEM_CONTRACT_DIR}/lfdem_contract.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${LFDEM_CONTRACT_DIR}
  COMMAND lfdemd_contract ${LFDEM_CONTRACT_DIR}/contract.json
          ${LFDEM_CONTRACT_DIR}/lfdem_contract.hpp
  DEPENDS lfdemd_contract
  COMMENT "Writing lfdemd's API contract for its clients"
  VERBATIM)
add_custom_target(lfdem_contract DEPENDS ${LFDEM_CONTRACT_DIR}/contract.json
                                         ${LFDEM_CONTRACT_DIR}/lfdem_contract.hpp)

# Issue 14's soak: a real lfdemd under --clients concurrent clients (tools/soak.cpp).
find_package(SQLite3 REQUIRED)
add_executable(lfdemd_soak tools/soak.cpp)
target_link_libraries(lfdemd_soak PRIVATE PkgConfig::LFDEM_HTTPLIB nlohmann_json::nlohmann_json
                                          CLI11::CLI11 SQLite::SQLite3 Threads::Threads)
target_compile_options(lfdemd_soak PRIVATE -Wall -Wextra)

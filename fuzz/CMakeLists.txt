# libFuzzer targets (LFDEM_BUILD_FUZZ=ON, clang only; fuzz/run.sh configures and runs them).
# The whole build then carries -fsanitize=fuzzer-no-link,address,undefined (top-level
# CMakeLists.txt); each target here adds libFuzzer's main.
foreach(target spec_parser configuration_text checkpoint_reader checkpoint_hdf5 results_log
               worker_status slurm_output sweep_body http_request)
  add_executable(fuzz_${target} ${CMAKE_CURRENT_SOURCE_DIR}/${target}.cpp)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
target_link_libraries(fuzz_spec_parser PRIVATE lfdem_spec)
target_link_libraries(fuzz_configuration_text PRIVATE lfdem_engine)
target_link_libraries(fuzz_checkpoint_reader PRIVATE lfdem_store)
target_link_libraries(fuzz_checkpoint_hdf5 PRIVATE lfdem_store)
# checkpoint_header.hpp (the unverified HDF5 reader) is internal to store/.
target_include_directories(fuzz_checkpoint_hdf5 PRIVATE ${LFDEM_SOURCE_DIR}/store/src)
target_link_libraries(fuzz_results_log PRIVATE lfdem_store)
# results_log.hpp is internal to store/.
target_include_directories(fuzz_results_log PRIVATE ${LFDEM_SOURCE_DIR}/store/src)
target_link_libraries(fuzz_worker_status PRIVATE lfdem_store)
target_link_libraries(fuzz_slurm_output PRIVATE lfdem_server_parse)
target_link_libraries(fuzz_sweep_body PRIVATE lfdem_server_parse)
# sweep_body.hpp is internal to server/.
target_include_directories(fuzz_sweep_body PRIVATE ${LFDEM_SOURCE_DIR}/server/src)
# The whole request path of lfdemd: the server library, its internal headers and httplib.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LFDEM_FUZZ_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
target_link_libraries(fuzz_http_request PRIVATE lfdem_server_lib PkgConfig::LFDEM_FUZZ_HTTPLIB)
target_include_directories(fuzz_http_request PRIVATE ${LFDEM_SOURCE_DIR}/server/src)
add_executable(fuzz_make_seeds ${CMAKE_CURRENT_SOURCE_DIR}/make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE lfdem_store)
target_include_directories(fuzz_make_seeds PRIVATE ${LFDEM_SOURCE_DIR}/store/src)

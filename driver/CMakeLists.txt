# lfdem_driver: one run from its parsed spec to its end (run_driver.hpp), shared by lfdemd's
# worker threads, `lfdem worker` (Slurm) and `lfdem run`. It sits between store/ and its callers.
add_library(lfdem_driver STATIC
  src/output_writers.cpp
  src/provenance.cpp
  src/run_driver.cpp
  src/staged_parent.cpp
  src/store_errors.cpp)
target_include_directories(lfdem_driver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lfdem_driver PUBLIC lfdem_store lfdem_spec lfdem_analysis lfdem_engine)
target_compile_options(lfdem_driver PRIVATE -Wall -Wextra)

add_subdirectory(cli)

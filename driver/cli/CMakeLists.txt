# The lfdem command: one simulation in the foreground, a configuration generator, a jamming fit,
# and the worker a Slurm batch script runs. The runs go through lfdem_driver; the binary lands
# at the top of the build directory (CMAKE_RUNTIME_OUTPUT_DIRECTORY), where tests look for it.
add_executable(lfdem main.cpp run_command.cpp generate_command.cpp fit_jamming_command.cpp args.cpp
  fit_wyart_cates_command.cpp fit_input.cpp
  worker_command.cpp job_dir_host.cpp progress_printer.cpp
  export_command.cpp fit_relaxation_command.cpp)
target_link_libraries(lfdem PRIVATE lfdem_driver lfdem_spec lfdem_store lfdem_engine lfdem_analysis
  CLI11::CLI11 Threads::Threads)
target_link_libraries(lfdem PRIVATE lfdem_build_info)
target_compile_options(lfdem PRIVATE -Wall -Wextra)

# The lfdem command: one simulation in the foreground, a configuration generator, a jamming fit,
# and the worker a Slurm batch script runs (which writes job files through lfdem_store).
add_executable(lfdem main.cpp run_command.cpp generate_command.cpp fit_jamming_command.cpp args.cpp
  worker_command.cpp)
target_link_libraries(lfdem PRIVATE lfdem_spec lfdem_store lfdem_engine lfdem_analysis CLI11::CLI11
  Threads::Threads)
target_compile_definitions(lfdem PRIVATE LFDEM_VERSION="${PROJECT_VERSION}")
target_compile_options(lfdem PRIVATE -Wall -Wextra)

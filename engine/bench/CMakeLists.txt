file(GLOB LFDEM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${LFDEM_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE lfdem_engine CLI11::CLI11)
endforeach()
# The flow curve's means and errors come from the project's one steady-state estimator.
target_link_libraries(lfdem_flow_curve PRIVATE lfdem_analysis)
target_link_libraries(lfdem_steady PRIVATE lfdem_analysis)
# The orderings benchmark analyses the engine's own assembled matrix with CHOLMOD directly.
target_include_directories(lfdem_orderings PRIVATE ${LFDEM_SOURCE_DIR}/engine/src)
target_link_libraries(lfdem_orderings PRIVATE lfdem_cholmod)

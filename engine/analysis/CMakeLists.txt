# Analysis of finished or running series (steady-state estimator, fits): pure functions on
# vectors, the standard library only, so the engine's commands and the daemon share them.
file(GLOB LFDEM_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(lfdem_analysis STATIC ${LFDEM_ANALYSIS_SOURCES})
target_include_directories(lfdem_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(lfdem_analysis PRIVATE -Wall -Wextra)
set_target_properties(lfdem_analysis PROPERTIES POSITION_INDEPENDENT_CODE ON)

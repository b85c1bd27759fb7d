# Run-spec JSON -> typed RunConfig. Kept out of lfdem_engine so that the engine links no JSON
# library; the lfdem command and the daemon both link this.
add_library(lfdem_spec STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/run_spec.cpp
                               ${CMAKE_CURRENT_SOURCE_DIR}/src/configuration_source.cpp
                               ${CMAKE_CURRENT_SOURCE_DIR}/src/spec_rows.cpp
                               ${CMAKE_CURRENT_SOURCE_DIR}/src/spec_docs.cpp)
target_include_directories(lfdem_spec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                      PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(lfdem_spec PUBLIC lfdem_engine lfdem_analysis nlohmann_json::nlohmann_json)
target_compile_options(lfdem_spec PRIVATE -Wall -Wextra)
set_target_properties(lfdem_spec PROPERTIES POSITION_INDEPENDENT_CODE ON)

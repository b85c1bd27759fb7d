# lfdemctl: the HTTP client of lfdemd. Links cpp-httplib and nlohmann-json only, never the engine.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LFDEM_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(lfdemctl_lib STATIC
  src/api.cpp
  src/args.cpp
  src/commands.cpp
  src/contract.cpp
  src/format.cpp
  src/inline_configuration.cpp
  src/structure_commands.cpp
  src/study_commands.cpp
  src/sweep_commands.cpp)
target_include_directories(lfdemctl_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
# The API contract, generated at build time from lfdemd's tables (server/CMakeLists.txt): the
# client compiles against that data and links nothing of the server, the store or the engine.
add_dependencies(lfdemctl_lib lfdem_contract)
target_include_directories(lfdemctl_lib PUBLIC ${LFDEM_CONTRACT_DIR})
target_link_libraries(lfdemctl_lib PUBLIC PkgConfig::LFDEM_HTTPLIB nlohmann_json::nlohmann_json
                                          Threads::Threads)
target_link_libraries(lfdemctl_lib PRIVATE CLI11::CLI11 lfdem_text)
target_compile_options(lfdemctl_lib PRIVATE -Wall -Wextra)

add_executable(lfdemctl src/main.cpp)
target_link_libraries(lfdemctl PRIVATE lfdemctl_lib)
target_compile_options(lfdemctl PRIVATE -Wall -Wextra)

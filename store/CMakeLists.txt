# store/: the SQLite job table and the HDF5 checkpoint and results files.
# Links the engine for its plain structs only; knows nothing of HTTP.
find_package(SQLite3 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# The store's plain records and checksums (sweep_records.hpp, checksum.hpp): no SQLite, no HDF5.
# server/'s parse room builds store records from request bodies with this alone.
add_library(lfdem_store_records STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/checksum.cpp)
target_include_directories(lfdem_store_records PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(lfdem_store_records PRIVATE -Wall -Wextra)
set_target_properties(lfdem_store_records PROPERTIES POSITION_INDEPENDENT_CODE ON)

file(GLOB LFDEM_STORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
list(REMOVE_ITEM LFDEM_STORE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/checksum.cpp)
add_library(lfdem_store STATIC ${LFDEM_STORE_SOURCES})
target_include_directories(lfdem_store PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                       PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(lfdem_store SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(lfdem_store PRIVATE ${HDF5_DEFINITIONS})
target_link_libraries(lfdem_store
  PUBLIC lfdem_store_records lfdem_engine lfdem_analysis Threads::Threads
  PRIVATE SQLite::SQLite3 ${HDF5_C_LIBRARIES} nlohmann_json::nlohmann_json)
target_compile_options(lfdem_store PRIVATE -Wall -Wextra)
set_target_properties(lfdem_store PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Header-only helpers shared by every layer, the client included (it links no engine code):
# lfdem/number_text.hpp, the one way numbers are printed.
add_library(lfdem_text INTERFACE)
target_include_directories(lfdem_text INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)

add_executable(nigori nigori.cpp)
target_link_libraries(nigori PRIVATE nigori_io nigori_case CLI11::CLI11 nigori_options
                                     nigori_warnings)
target_compile_definitions(nigori PRIVATE NIGORI_VERSION="${PROJECT_VERSION}")
set_target_properties(nigori PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# nigori report runs tools/report.py, embedded in the binary so it works from any directory.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/report.py NIGORI_REPORT_PY)
configure_file(report_script.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/report_script.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/report.py)

add_executable(nigori nigori.cpp shell_cli.cpp serve_cli.cpp report_cli.cpp)
target_include_directories(nigori PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(nigori PRIVATE nigori_cli nigori_serve nigori_shell nigori_run nigori_io nigori_case nigori_render
                                     CLI11::CLI11 nigori_options nigori_warnings)
target_compile_definitions(nigori PRIVATE NIGORI_VERSION="${PROJECT_VERSION}")
set_target_properties(nigori PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# Benchmark of the time step (tools/bench runs it).
add_executable(nigori_bench bench.cpp bench_render.cpp bench_serve.cpp)
target_link_libraries(nigori_bench PRIVATE nigori_serve nigori_case nigori_core nigori_render nigori_run CLI11::CLI11 fmt::fmt
                                           nigori_options nigori_warnings)
target_compile_definitions(nigori_bench PRIVATE NIGORI_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(nigori_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

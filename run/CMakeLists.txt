# A run: its directory, its step schedule, its outputs, starting from a case or a checkpoint,
# the driver loop, and the run, resume, branch, lineage and render commands over them.
add_library(nigori_run STATIC run_directory.cpp start.cpp outputs.cpp driver.cpp interrupt.cpp
                              run_log.cpp progress.cpp run.cpp lineage_tree.cpp render_source.cpp
                              render_command.cpp thread_governor.cpp)
target_include_directories(nigori_run PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nigori_run PUBLIC nigori_io nigori_core nigori_case nigori_replay nigori_render
                                        fmt::fmt spdlog::spdlog OpenMP::OpenMP_CXX
                                 PRIVATE nigori_warnings)
target_compile_definitions(nigori_run PRIVATE NIGORI_VERSION="${PROJECT_VERSION}")

# The render options shared by `nigori render` and the shell's render command.
add_library(nigori_cli STATIC render_cli.cpp)
target_include_directories(nigori_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nigori_cli PUBLIC nigori_run nigori_render CLI11::CLI11 PRIVATE nigori_options
                                        nigori_warnings)

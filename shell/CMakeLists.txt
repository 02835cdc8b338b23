pkg_check_modules(READLINE REQUIRED IMPORTED_TARGET readline)
add_library(nigori_shell STATIC session.cpp session_inspect.cpp commands.cpp console.cpp)
target_include_directories(nigori_shell PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nigori_shell PUBLIC nigori_run nigori_io nigori_case nigori_replay nigori_render
                                   PRIVATE nigori_cli PkgConfig::READLINE CLI11::CLI11 fmt::fmt
                                           nigori_options nigori_warnings)

# INTERFACE target carrying the project's warning flags (never set globally).
add_library(nigori_warnings INTERFACE)
target_compile_options(nigori_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)

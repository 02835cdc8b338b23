# INTERFACE target carrying determinism and configuration flags.
add_library(nigori_options INTERFACE)
# No fused multiply-add contraction: results must not depend on what the compiler fuses.
target_compile_options(nigori_options INTERFACE -ffp-contract=off)
if(NIGORI_REAL_FLOAT)
  target_compile_definitions(nigori_options INTERFACE NIGORI_REAL_FLOAT=1)
endif()
if(NIGORI_VALIDATE)
  target_compile_definitions(nigori_options INTERFACE NIGORI_VALIDATE=1)
endif()
if(NIGORI_SANITIZE)
  target_compile_options(nigori_options INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(nigori_options INTERFACE -fsanitize=address,undefined)
endif()

# nigori_replay: checkpoints (versioned container, cereal payload, XXH3 checksum); depends on
# nigori_core only. See checkpoint_format.h.
add_library(nigori_replay STATIC ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint.cpp)
target_include_directories(nigori_replay PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nigori_replay PUBLIC nigori_core
                                    PRIVATE cereal::cereal PkgConfig::XXHASH fmt::fmt
                                            nigori_warnings)
target_compile_definitions(nigori_replay PRIVATE NIGORI_VERSION="${PROJECT_VERSION}")

# nigori_case: TOML case files -> Case (settings), strictly validated; see cases/README.md.
add_library(nigori_case STATIC
  ${CMAKE_CURRENT_SOURCE_DIR}/case_keys.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/case_loader.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/slope_tank.cpp)
target_include_directories(nigori_case PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nigori_case PUBLIC nigori_core tomlplusplus::tomlplusplus fmt::fmt
                                  PRIVATE nigori_warnings)

file(GLOB NIGORI_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/sediment/*.cpp)
add_library(nigori_core STATIC ${NIGORI_CORE_SOURCES})
target_include_directories(nigori_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(nigori_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX nigori_options
                                  PRIVATE nigori_warnings muparser::muparser)

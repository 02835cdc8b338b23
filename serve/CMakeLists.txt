# nigori_serve: `nigori serve`, the browser view of a headless run (cpp-httplib, nlohmann-json;
# the page's plots are Chart.js from Debian's libjs-chart.js, read at start-up). The page's own
# files (assets/) are compiled into the library, so it serves from any directory.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(nlohmann_json REQUIRED CONFIG)

foreach(asset index.html app.js style.css)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/assets/${asset} text)
  string(MAKE_C_IDENTIFIER ${asset} id)
  set(NIGORI_ASSET_${id} "${text}")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/assets/${asset})
endforeach()
configure_file(serve_assets.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/serve_assets.h @ONLY)

add_library(nigori_serve STATIC live_session.cpp watch_source.cpp frame_service.cpp recorder.cpp
                               server.cpp)
target_include_directories(nigori_serve PUBLIC ${PROJECT_SOURCE_DIR}
                                        PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(nigori_serve PUBLIC nigori_shell nigori_run nigori_io nigori_case nigori_render
                                   PkgConfig::HTTPLIB nlohmann_json::nlohmann_json
                                   PRIVATE fmt::fmt nigori_options nigori_warnings)

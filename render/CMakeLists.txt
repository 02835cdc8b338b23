# nigori_render: headless frames (OSMesa, FreeType, libpng) and movies (ffmpeg); depends on
# core only.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(Freetype REQUIRED)
find_package(PNG REQUIRED)
find_file(NIGORI_FONT_FILE DejaVuSans.ttf
          PATHS /usr/share/fonts/truetype/dejavu /usr/share/fonts/TTF /usr/share/fonts/dejavu
          NO_DEFAULT_PATH
          DOC "TrueType font of frame labels (Debian package fonts-dejavu-core)")
if(NOT NIGORI_FONT_FILE)
  message(FATAL_ERROR "DejaVuSans.ttf not found: install the Debian package fonts-dejavu-core "
                      "(tools/install-deps), or pass -DNIGORI_FONT_FILE=/path/to/font.ttf")
endif()

file(GLOB NIGORI_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(nigori_render STATIC ${NIGORI_RENDER_SOURCES})
target_include_directories(nigori_render PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(nigori_render PRIVATE NIGORI_FONT_FILE="${NIGORI_FONT_FILE}")
target_link_libraries(nigori_render PUBLIC nigori_core
                                    PRIVATE PkgConfig::OSMESA Freetype::Freetype PNG::PNG fmt::fmt
                                            nigori_warnings)

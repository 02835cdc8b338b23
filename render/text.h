#pragma once
/// Anti-aliased text with FreeType and DejaVu Sans (Debian's fonts-dejavu-core).
#include <map>
#include <memory>
#include <string>
#include <utility>

#include "render/image.h"

namespace nigori::render {

/// The font file the build found (CMake: NIGORI_FONT_FILE), unless the environment variable
/// NIGORI_FONT names another TrueType file.
std::string DefaultFontPath();

enum class HAlign { Left, Centre, Right };
enum class VAlign { Top, Middle, Baseline, Bottom };

/// Draws UTF-8 text into an Image. Glyphs are rasterised once per pixel size and cached.
class TextRenderer {
  public:
    /// Throws std::runtime_error if FreeType cannot open fontPath.
    explicit TextRenderer(const std::string& fontPath = DefaultFontPath());
    ~TextRenderer();
    TextRenderer(const TextRenderer&) = delete;
    TextRenderer& operator=(const TextRenderer&) = delete;

    struct Extent {
        int width = 0;    ///< px, advance of the whole string
        int ascent = 0;   ///< px above the baseline (of the font, not of this string)
        int descent = 0;  ///< px below the baseline (positive)
    };
    Extent Measure(const std::string& text, int pixelSize);

    /// Draw text with its anchor at (x, y). Rotated: turned 90 degrees anticlockwise (reads
    /// bottom to top); the alignments then refer to the turned text's own axes.
    void Draw(Image& img, int x, int y, const std::string& text, int pixelSize, Rgba8 colour,
              HAlign h = HAlign::Left, VAlign v = VAlign::Baseline, bool rotated = false);

  private:
    struct Glyph {
        int width = 0, rows = 0, left = 0, top = 0;  ///< bitmap size and bearings, px
        int advance = 0;                             ///< px (26.6 rounded)
        unsigned index = 0;                          ///< FreeType glyph index (kerning)
        std::basic_string<unsigned char> coverage;   ///< rows x width, 0..255
    };
    const Glyph& Get(char32_t code, int pixelSize);
    int Kerning(unsigned left, unsigned right, int pixelSize);

    struct Impl;
    std::unique_ptr<Impl> impl;
    std::map<std::pair<int, char32_t>, Glyph> cache;
};

}  // namespace nigori::render

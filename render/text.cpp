#include "render/text.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <cstdlib>
#include <stdexcept>
#include <vector>

#ifndef NIGORI_FONT_FILE
#define NIGORI_FONT_FILE "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"
#endif

namespace nigori::render {

namespace {

/// Code points of a UTF-8 string (an invalid byte stands for itself).
std::u32string DecodeUtf8(const std::string& s) {
    std::u32string out;
    for (std::size_t i = 0; i < s.size();) {
        const auto b = static_cast<unsigned char>(s[i]);
        const int extra = b >= 0xF0 ? 3 : b >= 0xE0 ? 2 : b >= 0xC0 ? 1 : 0;
        char32_t code = extra == 0 ? b : b & (0x3F >> extra);
        bool ok = i + static_cast<std::size_t>(extra) < s.size();
        for (int k = 1; ok && k <= extra; ++k) {
            const auto c = static_cast<unsigned char>(s[i + k]);
            ok = (c & 0xC0) == 0x80;
            code = (code << 6) | (c & 0x3F);
        }
        if (!ok) {
            out += b;
            ++i;
        } else {
            out += code;
            i += static_cast<std::size_t>(extra) + 1;
        }
    }
    return out;
}

}  // namespace

std::string DefaultFontPath() {
    const char* env = std::getenv("NIGORI_FONT");
    return env != nullptr && *env != '\0' ? env : NIGORI_FONT_FILE;
}

struct TextRenderer::Impl {
    FT_Library library = nullptr;
    FT_Face face = nullptr;
    int size = 0;  ///< pixel size the face is set to
};

TextRenderer::TextRenderer(const std::string& fontPath) : impl(std::make_unique<Impl>()) {
    if (FT_Init_FreeType(&impl->library) != 0) {
        throw std::runtime_error("FreeType could not be initialised");
    }
    if (FT_New_Face(impl->library, fontPath.c_str(), 0, &impl->face) != 0) {
        FT_Done_FreeType(impl->library);
        throw std::runtime_error("cannot open the font " + fontPath +
                                 " (Debian package fonts-dejavu-core; or set NIGORI_FONT)");
    }
}

TextRenderer::~TextRenderer() {
    FT_Done_Face(impl->face);
    FT_Done_FreeType(impl->library);
}

const TextRenderer::Glyph& TextRenderer::Get(char32_t code, int pixelSize) {
    const auto key = std::make_pair(pixelSize, code);
    if (auto it = cache.find(key); it != cache.end()) return it->second;
    FT_Face face = impl->face;
    if (impl->size != pixelSize) {
        FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(pixelSize));
        impl->size = pixelSize;
    }
    Glyph g;
    g.index = FT_Get_Char_Index(face, code);
    if (FT_Load_Glyph(face, g.index, FT_LOAD_RENDER | FT_LOAD_TARGET_LIGHT) == 0) {
        const FT_Bitmap& bm = face->glyph->bitmap;
        g.width = static_cast<int>(bm.width);
        g.rows = static_cast<int>(bm.rows);
        g.left = face->glyph->bitmap_left;
        g.top = face->glyph->bitmap_top;
        g.advance = static_cast<int>((face->glyph->advance.x + 32) >> 6);
        g.coverage.resize(static_cast<std::size_t>(g.width) * g.rows);
        for (int r = 0; r < g.rows; ++r)
            for (int c = 0; c < g.width; ++c)
                g.coverage[static_cast<std::size_t>(r) * g.width + c] = bm.buffer[r * bm.pitch + c];
    }
    return cache.emplace(key, std::move(g)).first->second;
}

int TextRenderer::Kerning(unsigned left, unsigned right, int pixelSize) {
    if (left == 0 || right == 0 || !FT_HAS_KERNING(impl->face)) return 0;
    if (impl->size != pixelSize) {
        FT_Set_Pixel_Sizes(impl->face, 0, static_cast<FT_UInt>(pixelSize));
        impl->size = pixelSize;
    }
    FT_Vector k{};
    FT_Get_Kerning(impl->face, left, right, FT_KERNING_DEFAULT, &k);
    return static_cast<int>((k.x + 32) >> 6);
}

TextRenderer::Extent TextRenderer::Measure(const std::string& text, int pixelSize) {
    Extent e;
    unsigned previous = 0;
    for (const char32_t code : DecodeUtf8(text)) {
        const Glyph& g = Get(code, pixelSize);
        e.width += Kerning(previous, g.index, pixelSize) + g.advance;
        previous = g.index;
    }
    if (impl->size != pixelSize) {
        FT_Set_Pixel_Sizes(impl->face, 0, static_cast<FT_UInt>(pixelSize));
        impl->size = pixelSize;
    }
    const FT_Size_Metrics& m = impl->face->size->metrics;
    e.ascent = static_cast<int>((m.ascender + 32) >> 6);
    e.descent = static_cast<int>((-m.descender + 32) >> 6);
    return e;
}

void TextRenderer::Draw(Image& img, int x, int y, const std::string& text, int pixelSize,
                        Rgba8 colour, HAlign h, VAlign v, bool rotated) {
    const Extent e = Measure(text, pixelSize);
    // Pen position along the text (u) and baseline offset across it (w), in the text's frame.
    int u0 = h == HAlign::Left ? 0 : h == HAlign::Centre ? -e.width / 2 : -e.width;
    int base = 0;  // baseline relative to the anchor, down-positive in the text's frame
    switch (v) {
        case VAlign::Top:
            base = e.ascent;
            break;
        case VAlign::Middle:
            base = (e.ascent - e.descent) / 2;
            break;
        case VAlign::Baseline:
            break;
        case VAlign::Bottom:
            base = -e.descent;
            break;
    }
    // Text-frame pixel (u, w) lands at image (x + u, y + w), or turned anticlockwise at
    // (x + w, y - u).
    const auto put = [&](int u, int w, float alpha) {
        if (rotated) {
            img.Blend(x + w, y - u, colour, alpha);
        } else {
            img.Blend(x + u, y + w, colour, alpha);
        }
    };
    int pen = u0;
    unsigned previous = 0;
    for (const char32_t code : DecodeUtf8(text)) {
        const Glyph& g = Get(code, pixelSize);
        pen += Kerning(previous, g.index, pixelSize);
        previous = g.index;
        for (int r = 0; r < g.rows; ++r) {
            for (int c = 0; c < g.width; ++c) {
                const unsigned char cov = g.coverage[static_cast<std::size_t>(r) * g.width + c];
                if (cov != 0) put(pen + g.left + c, base - g.top + r, cov / 255.0f);
            }
        }
        pen += g.advance;
    }
}

}  // namespace nigori::render

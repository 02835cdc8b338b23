#pragma once
/// An 8-bit RGBA raster with rows from top to bottom, and the few drawing operations the
/// frame decorations need (filled rectangles, alpha blending).
#include <cstdint>
#include <vector>

namespace nigori::render {

struct Rgba8 {
    std::uint8_t r = 0, g = 0, b = 0, a = 255;
    bool operator==(const Rgba8&) const = default;
};

struct Image {
    int width = 0, height = 0;       ///< px
    std::vector<std::uint8_t> rgba;  ///< 4 * width * height bytes, row 0 at the top

    Image() = default;
    Image(int w, int h, Rgba8 fill = {255, 255, 255, 255});

    Rgba8 At(int x, int y) const;
    void Set(int x, int y, Rgba8 c);
    /// Fill [x0, x1) x [y0, y1), clipped to the image.
    void FillRect(int x0, int y0, int x1, int y1, Rgba8 c);
    /// Blend c over the pixel with coverage alpha in [0, 1] (ignored outside the image).
    void Blend(int x, int y, Rgba8 c, float alpha);
};

}  // namespace nigori::render

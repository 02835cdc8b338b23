#include "render/image.h"

#include <algorithm>

namespace nigori::render {

Image::Image(int w, int h, Rgba8 fill) : width(w), height(h) {
    rgba.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
    for (std::size_t i = 0; i < rgba.size(); i += 4) {
        rgba[i] = fill.r;
        rgba[i + 1] = fill.g;
        rgba[i + 2] = fill.b;
        rgba[i + 3] = fill.a;
    }
}

Rgba8 Image::At(int x, int y) const {
    const std::size_t i = 4 * (static_cast<std::size_t>(y) * width + x);
    return {rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]};
}

void Image::Set(int x, int y, Rgba8 c) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    const std::size_t i = 4 * (static_cast<std::size_t>(y) * width + x);
    rgba[i] = c.r;
    rgba[i + 1] = c.g;
    rgba[i + 2] = c.b;
    rgba[i + 3] = c.a;
}

void Image::FillRect(int x0, int y0, int x1, int y1, Rgba8 c) {
    x0 = std::max(x0, 0);
    y0 = std::max(y0, 0);
    x1 = std::min(x1, width);
    y1 = std::min(y1, height);
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) Set(x, y, c);
}

void Image::Blend(int x, int y, Rgba8 c, float alpha) {
    if (x < 0 || y < 0 || x >= width || y >= height || alpha <= 0) return;
    alpha = std::min(alpha, 1.0f);
    const std::size_t i = 4 * (static_cast<std::size_t>(y) * width + x);
    const auto mix = [alpha](std::uint8_t dst, std::uint8_t src) {
        return static_cast<std::uint8_t>(dst + alpha * (static_cast<float>(src) - dst) + 0.5f);
    };
    rgba[i] = mix(rgba[i], c.r);
    rgba[i + 1] = mix(rgba[i + 1], c.g);
    rgba[i + 2] = mix(rgba[i + 2], c.b);
    rgba[i + 3] = std::max(rgba[i + 3], static_cast<std::uint8_t>(255 * alpha));
}

}  // namespace nigori::render

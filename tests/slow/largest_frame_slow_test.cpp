// The largest frame the size checks allow renders (issue 15 item 13: 16384x16384 was allowed,
// then failed in OSMesa). 16384x8192 is 2^27 pixels: a 1 GiB float framebuffer for the
// interpolated style, the most llvmpipe makes. Slow: about 2 GB of memory and a few seconds a
// frame.
#include <gtest/gtest.h>

#include "case/case.h"
#include "render/frame_renderer.h"

namespace nigori::render {
namespace {

ParticleArrays Block(double d0) {
    ParticleArrays p;
    for (int j = 0; j < 20; ++j)
        for (int i = 0; i < 40; ++i) {
            p.Add(Vec2((i + 0.5) * d0, (j + 0.5) * d0), ParticleType::Fluid, 1000, 0);
            p.c.back() = static_cast<Real>(0.01 * i);
        }
    return p;
}

TEST(LargestFrame, RendersInterpolatedAtTheLimit) {
    FrameRenderer r;
    const ParticleArrays p = Block(0.01);
    for (const auto& [w, h] : std::vector<std::pair<int, int>>{
             {MaxFrameSize, static_cast<int>(MaxFramePixels / MaxFrameSize)},
             {static_cast<int>(MaxFramePixels / MaxFrameSize), MaxFrameSize}}) {
        FrameOptions o;
        o.width = w;
        o.height = h;
        o.spacing = 0.01;
        o.style = FrameStyle::Interpolated;
        o.range = ValueRange{0, 0.4};
        const Image img = r.Render(p, 0, o);
        EXPECT_EQ(img.width, w);
        EXPECT_EQ(img.height, h);
        // The middle of the block is fluid, coloured (not the background).
        const PlotArea& a = r.Geometry().plots.front();
        EXPECT_NE(img.At(a.x + a.width / 2, a.y + a.height / 2), BackgroundColour) << w << "x" << h;
    }
}

}  // namespace
}  // namespace nigori::render

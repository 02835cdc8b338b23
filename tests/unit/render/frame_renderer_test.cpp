// FrameRenderer on synthetic particle sets with known fields: colours where they must be,
// background and walls, colour bar, panels, deposit band, and the interpolated mode on a
// linear field. Every test runs with DISPLAY unset (render_test_support.h).
#include "render/frame_renderer.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "render/colormap.h"
#include "render/png_io.h"
#include "tests/unit/render/render_test_support.h"

namespace nigori::render {
namespace {

const ::testing::Environment* const noDisplay =
    ::testing::AddGlobalTestEnvironment(new testing::NoDisplay);

/// Pixel of world point (x, y) in plot k of the last frame.
std::pair<int, int> PixelOf(const FrameGeometry& g, double x, double y, std::size_t k = 0) {
    const PlotArea& a = g.plots[k];
    const double u = (x - g.view.x0) / (g.view.x1 - g.view.x0) * a.width;
    const double v = (g.view.y1 - y) / (g.view.y1 - g.view.y0) * a.height;
    return {a.x + static_cast<int>(std::floor(u)), a.y + static_cast<int>(std::floor(v))};
}

int Distance(Rgba8 a, Rgba8 b) {
    return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}

constexpr double D0 = 0.01;

FrameOptions Options(const std::string& style) {
    FrameOptions o;
    o.width = 800;
    o.height = 500;
    o.field = "concentration";
    o.style = ParseFrameStyle(style);
    o.spacing = D0;
    o.range = ValueRange{0, 1};
    o.view = ViewBox{-0.05, 0.45, -0.05, 0.25};
    return o;
}

TEST(FrameRenderer, RunsWithoutDisplay) {
    EXPECT_EQ(std::getenv("DISPLAY"), nullptr);
    FrameRenderer r;
    const ParticleArrays p = testing::Tank(0.2, 0.1, D0, [](double, double) { return 0.5; });
    const Image img = r.Render(p, 0, Options("discs"));
    EXPECT_EQ(img.width, 800);
    EXPECT_EQ(img.height, 500);
}

TEST(FrameRenderer, DiscsShowColourMapColourOfTheirValue) {
    FrameRenderer r;
    // Left half 0.2, right half 0.8.
    const ParticleArrays p =
        testing::Tank(0.4, 0.2, D0, [](double x, double) { return x < 0.2 ? 0.2 : 0.8; });
    const Image img = r.Render(p, 1.25, Options("discs"));
    const FrameGeometry& g = r.Geometry();
    ASSERT_EQ(g.plots.size(), 1u);
    const Colormap& viridis = Colormap::Get("viridis");
    // Particle centres away from the colour boundary.
    for (const double x : {0.055, 0.105, 0.155}) {
        for (const double y : {0.025, 0.105, 0.175}) {
            const auto [px, py] = PixelOf(g, x, y);
            EXPECT_LE(Distance(img.At(px, py), viridis.At(0.2)), 2) << x << " " << y;
            const auto [qx, qy] = PixelOf(g, x + 0.2, y);
            EXPECT_LE(Distance(img.At(qx, qy), viridis.At(0.8)), 2) << x + 0.2 << " " << y;
        }
    }
    // Above the water: background; below the floor: wall grey.
    const auto [bx, by] = PixelOf(g, 0.2, 0.23);
    EXPECT_EQ(img.At(bx, by), BackgroundColour);
    const auto [wx, wy] = PixelOf(g, 0.2, -0.015);
    EXPECT_EQ(img.At(wx, wy), WallColour);
    // Outside the plot, left of it: background.
    EXPECT_EQ(img.At(g.plots[0].x / 2, g.plots[0].y + g.plots[0].height / 2), BackgroundColour);

    // Colour bar: viridis from bottom (0) to top (1).
    ASSERT_TRUE(g.verticalBar);
    ASSERT_GT(g.barH, 20);
    const int cx = g.barX + g.barW / 2;
    EXPECT_LE(Distance(img.At(cx, g.barY + 1), viridis.At(1)), 3);
    EXPECT_LE(Distance(img.At(cx, g.barY + g.barH - 2), viridis.At(0)), 3);
    EXPECT_LE(Distance(img.At(cx, g.barY + g.barH / 2), viridis.At(0.5)), 3);
    // Some dark text (ticks, labels) right of the bar.
    int ink = 0;
    for (int y = g.barY; y < g.barY + g.barH; ++y)
        for (int x = g.barX + g.barW + 2; x < img.width; ++x) ink += img.At(x, y).r < 100;
    EXPECT_GT(ink, 100);
}

TEST(FrameRenderer, PngReadsBackWithItsSize) {
    testing::TempDir dir;
    FrameRenderer r;
    const ParticleArrays p = testing::Tank(0.2, 0.1, D0, [](double x, double) { return 5 * x; });
    FrameOptions o = Options("interpolated");
    o.width = 641;
    o.height = 359;
    const Image img = r.Render(p, 0.5, o);
    const std::string path = (dir.path / "frame.png").string();
    WritePng(img, path);
    const Image back = ReadPng(path);
    ASSERT_EQ(back.width, 641);
    ASSERT_EQ(back.height, 359);
    for (int y = 0; y < img.height; y += 7)
        for (int x = 0; x < img.width; x += 5)
            ASSERT_EQ(back.At(x, y), img.At(x, y)) << x << " " << y;
}

TEST(FrameRenderer, InterpolatedReproducesLinearFieldAwayFromEdges) {
    FrameRenderer r;
    const double W = 0.4, H = 0.2;
    const ParticleArrays p = testing::Tank(W, H, D0, [&](double x, double) { return x / W; });
    FrameOptions o = Options("interpolated");
    o.width = 1200;
    o.height = 700;
    const Image img = r.Render(p, 0, o);
    const FrameGeometry& g = r.Geometry();
    const Colormap& viridis = Colormap::Get("viridis");
    const PlotArea& a = g.plots[0];
    const double support = 2 * 1.2 * D0;
    // Each pixel must have the colour of a value within one colour-map step (1/255 of the
    // range) of the exact one, give or take the 8-bit rounding of a channel.
    const double step = 1.0 / 255;
    int checked = 0, wrong = 0;
    for (int py = a.y; py < a.y + a.height; py += 3) {
        for (int px = a.x; px < a.x + a.width; px += 3) {
            const double x = g.view.x0 + (px + 0.5 - a.x) / a.width * (g.view.x1 - g.view.x0);
            const double y = g.view.y1 - (py + 0.5 - a.y) / a.height * (g.view.y1 - g.view.y0);
            if (x < support || x > W - support || y < support || y > H - support) continue;
            ++checked;
            int nearest = 255;
            for (int k = -16; k <= 16; ++k)
                nearest =
                    std::min(nearest, Distance(img.At(px, py), viridis.At(x / W + k * step / 16)));
            if (nearest > 1) {
                ADD_FAILURE() << "pixel at x = " << x << " m, y = " << y << " m is " << nearest
                              << " levels from the colours of C = " << x / W << " +- 1 step";
                if (++wrong > 5) return;
            }
        }
    }
    EXPECT_GT(checked, 1000);
    // The water ends at its nominal surface H (half a spacing above the top row).
    const auto [sx, sy] = PixelOf(g, W / 2, H + 0.3 * D0);
    EXPECT_EQ(img.At(sx, sy), BackgroundColour);
    const auto [ix, iy] = PixelOf(g, W / 2, H - 0.2 * D0);
    EXPECT_LE(Distance(img.At(ix, iy), viridis.At(0.5)), 2);
}

TEST(FrameRenderer, ZoomedSpritesWiderThanLargestPointStillDraw) {
    // 16 px per mm: kernel sprites of ~770 px, wider than llvmpipe's 255 px points, go through
    // the geometry-shader quads; the field and the view edges must not change.
    FrameRenderer r;
    const double W = 0.4, H = 0.2;
    const ParticleArrays p = testing::Tank(W, H, D0, [&](double x, double) { return x / W; });
    FrameOptions o = Options("interpolated");
    o.view = ViewBox{0.2, 0.25, 0.1, 0.125};
    const Image img = r.Render(p, 0, o);
    const FrameGeometry& g = r.Geometry();
    const Colormap& viridis = Colormap::Get("viridis");
    for (const double x : {0.201, 0.2225, 0.249}) {
        const auto [px, py] = PixelOf(g, x, 0.11);
        EXPECT_LE(Distance(img.At(px, py), viridis.At(x / W)), 2) << x;
    }
    o.style = FrameStyle::Discs;  // discs of 160 px: point sprites
    const Image discs = r.Render(p, 0, o);
    const auto [cx, cy] = PixelOf(g, 0.225, 0.115);
    EXPECT_LE(Distance(discs.At(cx, cy), viridis.At(0.225 / W)), 2);
}

TEST(FrameRenderer, LoneDropStaysVisibleWhenInterpolated) {
    FrameRenderer r;
    ParticleArrays p = testing::Tank(0.2, 0.05, D0, [](double, double) { return 0.3; });
    p.Add(Vec2(0.3, 0.2), ParticleType::Fluid, 1000, 0);
    p.c.back() = 0.9;
    const Image img = r.Render(p, 0, Options("interpolated"));
    const auto [px, py] = PixelOf(r.Geometry(), 0.3, 0.2);
    EXPECT_LE(Distance(img.At(px, py), Colormap::Get("viridis").At(0.9)), 2);
}

TEST(FrameRenderer, PanelsStackWithOneColourBar) {
    FrameRenderer r;
    const ParticleArrays a = testing::Tank(0.4, 0.1, D0, [](double, double) { return 0.1; });
    const ParticleArrays b = testing::Tank(0.4, 0.1, D0, [](double, double) { return 0.6; });
    FrameOptions o = Options("auto");
    o.range.reset();
    o.height = 0;  // from the aspect ratio
    const Image img = r.RenderPanels({{&a, 1}, {&b, 2}, {&a, 3}}, o);
    const FrameGeometry& g = r.Geometry();
    ASSERT_EQ(g.plots.size(), 3u);
    EXPECT_EQ(img.height, r.Geometry().plots.back().y + g.plots.back().height +
                              (img.height - g.plots.back().y - g.plots.back().height));
    for (int k = 1; k < 3; ++k) {
        EXPECT_GT(g.plots[k].y, g.plots[k - 1].y + g.plots[k - 1].height);
        EXPECT_EQ(g.plots[k].width, g.plots[0].width);
    }
    // Shared range from 0 (concentration) over both fields: a nice round top.
    EXPECT_EQ(g.range.lo, 0);
    EXPECT_NEAR(g.range.hi, 0.6, 1e-12);
    const Colormap& viridis = Colormap::Get("viridis");
    const auto [x1, y1] = PixelOf(g, 0.2, 0.05, 0);
    const auto [x2, y2] = PixelOf(g, 0.2, 0.05, 1);
    EXPECT_LE(Distance(img.At(x1, y1), viridis.At(0.1 / 0.6)), 2);
    EXPECT_LE(Distance(img.At(x2, y2), viridis.At(1.0)), 2);
    if (g.verticalBar) {
        EXPECT_EQ(g.barY, g.plots[0].y);
        EXPECT_EQ(g.barY + g.barH, g.plots[2].y + g.plots[2].height);
    }
}

TEST(FrameRenderer, DepositIsABandOnTheBed) {
    FrameRenderer r;
    ParticleArrays p = testing::Tank(0.4, 0.1, D0, [](double, double) { return 0.0; });
    // 0.3 mm of deposit on the right half of the bed.
    for (std::size_t i = 0; i < p.Size(); ++i)
        if (p.Type(i) == ParticleType::Wall && p.x[i].x() > 0.2)
            p.deposit[i] = static_cast<Real>(0.3e-3 * D0 * (1 - 0.4));
    FrameOptions o = Options("discs");
    o.field = "velocity";
    const Image img = r.Render(p, 0, o);
    const FrameGeometry& g = r.Geometry();
    EXPECT_EQ(g.depositScale, 100);  // 0.3 mm x 100 = 3 spacings
    const auto [dx, dy] = PixelOf(g, 0.3, 0.01);
    EXPECT_EQ(img.At(dx, dy), DepositColour);
    const auto [nx, ny] = PixelOf(g, 0.1, 0.01);
    EXPECT_NE(img.At(nx, ny), DepositColour);
}

// With grain-size classes the band is coloured by the deposit's d50: fines dark, coarse light.
TEST(FrameRenderer, GradedDepositIsColouredByItsD50) {
    FrameRenderer r;
    ParticleArrays p = testing::Tank(0.4, 0.1, D0, [](double, double) { return 0.0; });
    p.SetClasses({"fine", "coarse"}, {80e-6, 150e-6});
    const Real layer = static_cast<Real>(0.3e-3 * D0 * (1 - 0.4));
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Wall || p.x[i].x() < 0.05 || p.x[i].x() > 0.35) continue;
        (p.x[i].x() < 0.2 ? p.depositClass[0] : p.depositClass[1])[i] = layer;
    }
    p.SumClasses();
    FrameOptions o = Options("discs");
    o.field = "velocity";
    const Image img = r.Render(p, 0, o);
    const FrameGeometry& g = r.Geometry();
    const auto [fx, fy] = PixelOf(g, 0.1, 0.01);
    const auto [cx, cy] = PixelOf(g, 0.3, 0.01);
    const Rgba8 fine = img.At(fx, fy), coarse = img.At(cx, cy);
    EXPECT_NE(fine, DepositColour);
    EXPECT_NE(coarse, DepositColour);
    EXPECT_LT(fine.r + fine.g + fine.b + 150, coarse.r + coarse.g + coarse.b);  // darker
    // The legend's swatch is the d50 scale: dark at its left end, light at its right.
    const auto swatch =
        std::find_if(g.decorations.begin(), g.decorations.end(),
                     [](const Decoration& d) { return d.what == "deposit swatch"; });
    ASSERT_NE(swatch, g.decorations.end());
    const int my = (swatch->box.y0 + swatch->box.y1) / 2;
    EXPECT_LT(Distance(img.At(swatch->box.x0 + 1, my), fine), 40);
    EXPECT_LT(Distance(img.At(swatch->box.x1 - 2, my), coarse), 40);
}

TEST(FrameRenderer, BadOptionsSayWhatIsExpected) {
    FrameRenderer r;
    const ParticleArrays p = testing::Tank(0.1, 0.1, D0, [](double, double) { return 0.0; });
    FrameOptions o = Options("discs");
    o.field = "salinity";
    try {
        r.Render(p, 0, o);
        FAIL() << "no error for an unknown field";
    } catch (const std::invalid_argument& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("salinity"), std::string::npos);
        EXPECT_NE(msg.find("concentration"), std::string::npos);
        EXPECT_NE(msg.find("velocity"), std::string::npos);
    }
    o = Options("discs");
    o.colormap = "jet";
    EXPECT_THROW(r.Render(p, 0, o), std::invalid_argument);
    o = Options("discs");
    o.range = ValueRange{1, 1};
    EXPECT_THROW(r.Render(p, 0, o), std::invalid_argument);
    EXPECT_THROW(ParseFrameStyle("smooth"), std::invalid_argument);
}

/// The settling column of cases/settling_column.toml (0.05 m wide, 0.1 m of water, d0 = 2.5 mm)
/// with a deposit on its bed: a tall, narrow plot, where the scale bar's label and the deposit
/// legend share little room.
ParticleArrays SettlingColumn() {
    constexpr double d0 = 0.0025;
    ParticleArrays p = testing::Tank(0.05, 0.1, d0, [](double, double y) { return 0.1 * y; });
    for (std::size_t i = 0; i < p.Size(); ++i)
        if (p.Type(i) == ParticleType::Wall) p.deposit[i] = static_cast<Real>(0.2 * d0 * 0.6);
    return p;
}

/// Every decoration of the last frame lies inside it and no two share a pixel.
void ExpectDecorationsApart(const FrameGeometry& g, const Image& img, const std::string& what) {
    ASSERT_FALSE(g.decorations.empty()) << what;
    for (std::size_t i = 0; i < g.decorations.size(); ++i) {
        const Decoration& a = g.decorations[i];
        EXPECT_FALSE(a.box.Empty()) << what << ": " << a.what;
        EXPECT_TRUE(a.box.x0 >= 0 && a.box.y0 >= 0 && a.box.x1 <= img.width &&
                    a.box.y1 <= img.height)
            << what << ": " << a.what << " [" << a.box.x0 << ", " << a.box.x1 << ") x [" << a.box.y0
            << ", " << a.box.y1 << ") is outside the " << img.width << "x" << img.height
            << " frame";
        for (std::size_t j = i + 1; j < g.decorations.size(); ++j) {
            const Decoration& b = g.decorations[j];
            EXPECT_FALSE(a.box.Overlaps(b.box))
                << what << ": " << a.what << " [" << a.box.x0 << ", " << a.box.x1 << ") x ["
                << a.box.y0 << ", " << a.box.y1 << ") overlaps " << b.what << " [" << b.box.x0
                << ", " << b.box.x1 << ") x [" << b.box.y0 << ", " << b.box.y1 << ")";
        }
        // Nor a decoration a plot.
        for (const PlotArea& plot : g.plots) {
            const PixelBox inside{plot.x, plot.y, plot.x + plot.width, plot.y + plot.height};
            EXPECT_FALSE(a.box.Overlaps(inside)) << what << ": " << a.what << " is on a plot";
        }
    }
}

TEST(FrameRenderer, LegendItemsNeverOverlapAtSmallSizes) {
    // Issue 15 item 14: at 640x360 the deposit legend ran over the scale bar's label.
    FrameRenderer r;
    const ParticleArrays column = SettlingColumn();
    const ParticleArrays wide = testing::Tank(0.4, 0.1, D0, [](double, double) { return 0.3; });
    ParticleArrays wideDeposit = wide;
    for (std::size_t i = 0; i < wideDeposit.Size(); ++i)
        if (wideDeposit.Type(i) == ParticleType::Wall)
            wideDeposit.deposit[i] = static_cast<Real>(0.2 * D0 * 0.6);
    struct Case {
        const ParticleArrays* p;
        const char* name;
        int width, height;
    };
    for (const Case& c : std::vector<Case>{{&column, "column", 640, 360},
                                           {&column, "column", 480, 270},
                                           {&column, "column", 320, 180},
                                           {&column, "column", 1600, 600},
                                           {&column, "column", 360, 640},
                                           {&wideDeposit, "wide tank", 640, 360},
                                           {&wideDeposit, "wide tank", 320, 240},
                                           {&wideDeposit, "wide tank", 1600, 600},
                                           {&wide, "wide tank without deposit", 320, 180}}) {
        FrameOptions o;
        o.width = c.width;
        o.height = c.height;
        o.spacing = c.p == &column ? 0.0025 : D0;
        const std::string what = fmt::format("{} at {}x{}", c.name, c.width, c.height);
        const Image img = r.Render(*c.p, 12.5, o);
        const FrameGeometry& g = r.Geometry();
        const bool legend =
            std::any_of(g.decorations.begin(), g.decorations.end(),
                        [](const Decoration& d) { return d.what == "deposit label"; });
        EXPECT_EQ(legend, c.p != &wide) << what;
        ExpectDecorationsApart(g, img, what);
    }
    // Stacked panels of the column (the height follows from the width).
    FrameOptions o;
    o.width = 640;
    o.height = 0;
    o.spacing = 0.0025;
    const Image img = r.RenderPanels({{&column, 1}, {&column, 2}}, o);
    ExpectDecorationsApart(r.Geometry(), img, "two panels of the column at width 640");
}

TEST(FrameRenderer, SizeOverTheLargestFrameIsRefused) {
    // Issue 15 item 13: 16384x16384 passed the checks, then failed in OSMesa ("no float
    // framebuffer"). The refusal names the largest frame.
    FrameRenderer r;
    const ParticleArrays p = testing::Tank(0.1, 0.1, D0, [](double, double) { return 0.0; });
    FrameOptions o = Options("interpolated");
    for (const auto& [w, h] : std::vector<std::pair<int, int>>{{16384, 16384}, {16384, 8193}}) {
        o.width = w;
        o.height = h;
        try {
            r.Render(p, 0, o);
            FAIL() << w << "x" << h << " was not refused";
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find("16384x8192"), std::string::npos) << e.what();
        }
    }
    // Panels whose height follows from the width: refused by the figure's size.
    o.width = 16384;
    o.height = 0;
    const ParticleArrays tall = testing::Tank(0.05, 0.2, D0, [](double, double) { return 0.0; });
    try {
        r.RenderPanels({{&tall, 1}, {&tall, 2}}, o);
        FAIL() << "a figure taller than 16384 px was not refused";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("smaller width"), std::string::npos) << e.what();
    }
}

TEST(FieldValues, SpacingFromNearestNeighbours) {
    const ParticleArrays p = testing::Tank(0.3, 0.2, 0.004, [](double, double) { return 0.0; });
    EXPECT_NEAR(EstimateSpacing(p), 0.004, 1e-9);
}

TEST(FieldValues, TicksAndRanges) {
    EXPECT_EQ(Ticks(0, 1, 5), (std::vector<double>{0, 0.2, 0.4, 0.6, 0.8, 1.0}));
    const ValueRange r = NiceRange("concentration", {0.013, 0.287});
    EXPECT_EQ(r.lo, 0);
    EXPECT_NEAR(r.hi, 0.3, 1e-12);
    EXPECT_EQ(TickLabel(0.05, 0.05), "0.05");
    EXPECT_EQ(TickLabel(20000, 5000), "20000");
    EXPECT_EQ(PrettyUnit("m^2/s^3"), "m²/s³");
    EXPECT_EQ(PrettyUnit("1"), "");
}

TEST(Colormap, MatplotlibEndsAndUnknownNames) {
    const Colormap& v = Colormap::Get("viridis");
    EXPECT_EQ(v.At(0), (Rgba8{68, 1, 84, 255}));
    EXPECT_EQ(v.At(1), (Rgba8{253, 231, 37, 255}));
    for (const std::string& name : Colormap::Names()) EXPECT_EQ(Colormap::Get(name).Name(), name);
    try {
        Colormap::Get("rainbow");
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("viridis, magma"), std::string::npos);
    }
}

}  // namespace
}  // namespace nigori::render

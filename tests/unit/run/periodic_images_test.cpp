// Periodic images for rendering (issue 17 item 3): a particle near a periodic side is drawn on
// the other side too, with its fields.
#include <gtest/gtest.h>

#include "run/render_source.h"

namespace nigori {
namespace {

TEST(PeriodicImages, ParticlesNearASideAppearAcrossThePeriod) {
    ParticleArrays p;
    p.Add(Vec2(0.01, 0.5), ParticleType::Fluid, 1000, 0);   // near x = 0: one image
    p.Add(Vec2(0.99, 0.99), ParticleType::Fluid, 1000, 0);  // in a corner: three
    p.Add(Vec2(0.5, 0.5), ParticleType::Fluid, 1000, 0);    // inside: none
    p.Add(Vec2(0.0, 0.2), ParticleType::Wall, 1000, 1);     // walls are not copied
    p.c = {0.1, 0.2, 0.3, 0};
    const PeriodicImages images{true, true, Vec2(0, 0), Vec2(1, 1), 0.05};
    AddPeriodicImages(images, p);
    ASSERT_EQ(p.Size(), 8u);
    EXPECT_EQ(p.x[4], Vec2(1.01, 0.5));
    EXPECT_EQ(p.c[4], 0.1);
    EXPECT_NEAR((p.x[5] - Vec2(-0.01, 0.99)).norm(), 0, 1e-15);
    EXPECT_NEAR((p.x[6] - Vec2(0.99, -0.01)).norm(), 0, 1e-15);
    EXPECT_NEAR((p.x[7] - Vec2(-0.01, -0.01)).norm(), 0, 1e-15);
    EXPECT_EQ(p.c[7], 0.2);
    // Not periodic: nothing added.
    ParticleArrays q;
    q.Add(Vec2(0.01, 0.5), ParticleType::Fluid, 1000, 0);
    AddPeriodicImages(PeriodicImages{}, q);
    EXPECT_EQ(q.Size(), 1u);
}

}  // namespace
}  // namespace nigori

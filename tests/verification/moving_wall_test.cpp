// Moving walls (issue 17 item 5): a piston pushes the water and never lets it through; the water
// keeps in contact with its face.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/simulation.h"

namespace nigori {
namespace {

// A piston (the left wall) moves right at 5 cm/s for 0.4 s into water at rest.
TEST(MovingWall, PistonPushesTheWaterAtItsSpeed) {
    const Real d0 = 0.005, speed = 0.05, stop = 0.4;
    SimulationSettings s;
    s.particles.spacing = d0;
    s.fluidBlocks.push_back({"water", Vec2(0, 0), Vec2(0.3, 0.1), 1000.0});
    WallPolyline piston;
    piston.name = "piston";
    piston.points = {Vec2(0, 0.2), Vec2(0, 0)};  // solid on the right of downwards: x < 0
    piston.motion.velocity = Vec2(speed, 0);
    piston.motion.stop = stop;
    s.walls.push_back(piston);
    s.walls.push_back({"tank", {Vec2(-0.05, 0), Vec2(0.6, 0), Vec2(0.6, 0.2)}, true});
    Simulation sim(s);
    const ParticleArrays& p = sim.Particles();
    std::vector<Vec2> x0;
    for (std::size_t i = 0; i < p.Size(); ++i) x0.push_back(p.x[i]);
    const int n0 = sim.NumFluid();
    Real pushed = 0, samples = 0;
    while (sim.Time() < stop - 1e-12) {
        ASSERT_EQ(sim.Step(stop - sim.Time()), StepOk);
        const Real face = speed * sim.Time();
        for (std::size_t i = 0; i < p.Size(); ++i) {
            if (p.Type(i) != ParticleType::Fluid) continue;
            EXPECT_GT(p.x[i].x(), face)
                << "a fluid particle behind the piston at t = " << sim.Time();
            // The water in contact, away from the bed and the surface, after the start-up.
            if (sim.Time() > 0.1 && p.x[i].x() < face + 2 * d0 && p.x[i].y() > 0.02 &&
                p.x[i].y() < 0.08) {
                pushed += p.u[i].x();
                samples += 1;
            }
        }
    }
    // The piston's particles moved by exactly speed * stop (to the rounding of the steps).
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) == ParticleType::Fluid || p.group[i] != 0) continue;
        EXPECT_NEAR(p.x[i].x() - x0[i].x(), speed * stop, 1e-12);
        EXPECT_EQ(p.x[i].y(), x0[i].y());
    }
    // The wall guard's polyline moved with it.
    EXPECT_NEAR(sim.Settings().walls[0].points[0].x(), speed * stop, 1e-15);
    // The water keeps in contact with the face: the first particle of each row (away from the
    // bed and the surface) half a spacing in front of it, as on the lattice at the start.
    const Real face = speed * stop;
    std::vector<Real> nearest(20, 1);
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid || p.x[i].y() < 0.02 || p.x[i].y() > 0.08) continue;
        const auto row = static_cast<std::size_t>(p.x[i].y() / d0);
        nearest[row] = std::min(nearest[row], p.x[i].x() - face);
    }
    Real gap = 0, rows = 0;
    for (const Real g : nearest) {
        if (g < 1) {
            gap += g;
            rows += 1;
        }
    }
    gap /= rows;
    const Real mean = pushed / samples;
    std::printf(
        "piston at %.3f m/s: the water within 2 d0 of it moves at %.4f m/s (%+.1f %%); the "
        "first particle of a row is %.3f d0 in front of the face at the end\n",
        speed, mean, 100 * (mean / speed - 1), gap / d0);
    EXPECT_NEAR(gap, 0.5 * d0, 0.25 * d0);
    EXPECT_EQ(sim.NumFluid(), n0);
    // After it stops, the wall is at rest again.
    ASSERT_EQ(sim.Step(), StepOk);
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid && p.group[i] == 0) {
            EXPECT_EQ(p.u[i], Vec2(0, 0));
        }
    }
}

}  // namespace
}  // namespace nigori

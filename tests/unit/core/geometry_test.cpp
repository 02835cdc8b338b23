#include "core/geometry.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "core/simulation.h"

namespace nigori {
namespace {

SimulationSettings FilledBox(bool closed) {
    SimulationSettings s;
    s.particles.spacing = 0.01;
    s.fluidBlocks.push_back({"water", Vec2(0, 0), Vec2(0.2, 0.1), 1000.0});
    std::vector<Vec2> pts = {Vec2(0, 0.1), Vec2(0, 0), Vec2(0.2, 0), Vec2(0.2, 0.1)};
    if (closed) pts.push_back(Vec2(0, 0.1));
    s.walls.push_back({"box", pts, true});
    return s;
}

TEST(Geometry, LatticeContinuesIntoWallsAndCorners) {
    // A box closed by a lid and filled with water: wall and dummy layers continue the fluid
    // lattice, so every fluid particle -- corners included -- has exactly the lattice n0.
    Simulation sim(FilledBox(true));
    const auto& p = sim.Particles();
    int fluid = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        ++fluid;
        EXPECT_NEAR(p.n[i] / sim.N0(), 1.0, 1e-12) << "x = " << p.x[i].transpose();
    }
    EXPECT_EQ(fluid, 20 * 10);
    // No two particles closer than the de-duplication distance.
    for (std::size_t i = 0; i < p.Size(); ++i)
        for (std::size_t j = i + 1; j < p.Size(); ++j)
            ASSERT_GE((p.x[i] - p.x[j]).norm(), 0.75 * 0.01);
}

TEST(Geometry, SignedDistanceAndLayers) {
    const SimulationSettings s = FilledBox(false);
    const WallPolyline& w = s.walls[0];
    EXPECT_NEAR(SignedDistance(w, Vec2(0.1, 0.03)), 0.03, 1e-12);    // above the floor
    EXPECT_NEAR(SignedDistance(w, Vec2(0.1, -0.02)), -0.02, 1e-12);  // inside the floor
    EXPECT_NEAR(SignedDistance(w, Vec2(0.05, 0.06)), 0.05, 1e-12);   // nearest: left wall
    EXPECT_GT(SignedDistance(w, Vec2(0.1, 0.5)), 0);                 // above the open top
    EXPECT_EQ(DummyLayers(2.4 * 0.01, 0.01), 2);                     // isph.md §3.1
    // Open box: walls and dummies at (k + 1/2) d0 behind the surface.
    Simulation sim(s);
    const auto& p = sim.Particles();
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) == ParticleType::Wall) {
            EXPECT_NEAR(-SignedDistance(w, p.x[i]), 0.005, 0.0021 + 1e-12);
        } else if (p.Type(i) == ParticleType::Dummy) {
            EXPECT_LT(SignedDistance(w, p.x[i]), -0.01 + 1e-12);
        }
    }
}

TEST(Geometry, EstimateCountsWhatBuildParticlesMakesWithoutOverflow) {
    SimulationSettings s;
    s.particles.spacing = 0.01;
    s.fluidBlocks.push_back({"water", Vec2(0, 0), Vec2(0.5, 0.3), 1000.0});
    s.walls.push_back({"tank", {Vec2(0, 0.5), Vec2(0, 0), Vec2(0.5, 0), Vec2(0.5, 0.5)}, true});
    ParticleArrays p;
    BuildParticles(s, p);
    std::size_t fluid = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) fluid += p.Type(i) == ParticleType::Fluid;
    const ParticleEstimate e = EstimateParticles(s);
    EXPECT_EQ(e.fluid.at(0), 1500.0);
    EXPECT_LE(static_cast<double>(fluid), e.fluid[0]);
    EXPECT_GE(e.Total(), static_cast<double>(p.Size()));
    EXPECT_LE(e.Total(), 1.5 * static_cast<double>(p.Size()));
    // 2^31 spacings tall: counted, not wrapped round to an empty block.
    s.fluidBlocks[0].upper = Vec2(0.5, 2147483648.0 * 0.01);
    EXPECT_GT(EstimateParticles(s).fluid[0], 1e11);
}

// Found by the case-file fuzzer: every wall and dummy candidate was tested against every
// segment of its wall, so a wall of thousands of points took tens of seconds to build (a
// hang at the fuzzer's 20 s). A floor of 20 000 segments (a gentle ripple, 20 m long) is
// built in about a second now; before, it took minutes. The particles are unchanged bit
// for bit (the state pins of tests/unit/replay hold).
TEST(Geometry, AWallOfManyPointsIsBuiltInLinearTime) {
    SimulationSettings s;
    s.particles.spacing = 0.01;
    s.fluidBlocks.push_back({"water", Vec2(0, 0.05), Vec2(0.2, 0.15), 1000.0});
    std::vector<Vec2> pts = {Vec2(0, 0.3)};
    for (int k = 0; k <= 20000; ++k) pts.emplace_back(k * 0.001, 0.002 * std::sin(k * 0.01));
    pts.emplace_back(20.0, 0.3);
    s.walls.push_back({"ripple", pts, true});
    const auto t0 = std::chrono::steady_clock::now();
    ParticleArrays p;
    BuildParticles(s, p);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(seconds, 10.0);
    std::size_t walls = 0;
    for (const auto t : p.type) walls += t == static_cast<std::uint8_t>(ParticleType::Wall);
    EXPECT_GT(walls, 2000u);  // 20 m of floor at 0.01 m, and the two side walls
}

}  // namespace
}  // namespace nigori

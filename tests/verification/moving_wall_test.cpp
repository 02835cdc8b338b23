// Moving walls (issue 17 item 5): a piston pushes the water and never lets it through; the water
// keeps in contact with its face.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "case/case_loader.h"
#include "core/simulation.h"
#include "core/wall_motion.h"
#include "tests/support/case_errors.h"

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
    // By then the collapse of the block's free right end has drawn the water at the piston down
    // from 0.1 m to about 0.075 m (the rarefaction reaches the piston at about 0.3 s), so the
    // rows counted end two spacings below the water's top there.
    Real top = 0;
    for (std::size_t i = 0; i < p.Size(); ++i)
        if (p.Type(i) == ParticleType::Fluid && p.x[i].x() < face + 5 * d0)
            top = std::max(top, p.x[i].y());
    EXPECT_GT(top, 0.06);
    const Real upper = std::min(Real(0.08), top - 2 * d0);
    std::vector<Real> nearest(20, 1);
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid || p.x[i].y() < 0.02 || p.x[i].y() >= upper) continue;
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
        "first particle of a row (y = 0.02 .. %.3f m, the water's top there %.4f m) is %.3f d0 "
        "in front of the face at the end\n",
        speed, mean, 100 * (mean / speed - 1), upper, top, gap / d0);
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

// A velocity formula of t is integrated exactly for polynomials within a panel; a constant
// velocity keeps its exact closed form; the path depends on t only, not on the calls before.
TEST(WallPath, FormulaIsIntegratedAndTheConstantKeepsItsClosedForm) {
    WallMotion m;
    m.velocityFormula = {"", "1.5*min(t/0.05, 1)"};  // 1.5 m/s reached after 50 ms
    m.start = 0;
    m.stop = 0.3;
    WallPath path(m);
    EXPECT_EQ(path.Velocity(0.025), Vec2(0, 0.75));
    EXPECT_EQ(path.Velocity(0.31), Vec2(0, 0));
    // Ramp 1.5 t^2 / (2 * 0.05) to 0.05 s, then 1.5 m/s: a kink on a panel boundary.
    EXPECT_NEAR(path.Displacement(0.02).y(), 15 * 0.02 * 0.02, 1e-15);
    EXPECT_NEAR(path.Displacement(0.2).y(), 0.0375 + 1.5 * 0.15, 1e-14);
    EXPECT_NEAR(path.Displacement(1.0).y(), 0.0375 + 1.5 * 0.25, 1e-14);  // stopped at 0.3 s
    EXPECT_EQ(path.Displacement(1.0).x(), 0);
    WallPath fresh(m);  // another order of calls: the same bits
    EXPECT_EQ(fresh.Displacement(0.2), path.Displacement(0.2));
    EXPECT_EQ(fresh.Displacement(0.1234567), path.Displacement(0.1234567));

    WallMotion c;
    c.velocity = Vec2(0, 1.5);
    c.stop = 0.3;
    WallPath constant(c);
    for (const Real t : {0.0, 0.1, 0.2999, 0.5})
        EXPECT_EQ(constant.Displacement(t), c.Displacement(t));
}

TEST(WallPath, FormulaKeyRoundTripsAndBadFormulaIsRefused) {
    const std::string head =
        "schema_version = 1\n[particles]\nspacing = 0.01\n[[fluid]]\nbox = [0.0, 0.0, 0.1, "
        "0.1]\n[[wall]]\npoints = [[0.0, 0.3], [0.0, 0.0], [0.5, 0.0]]\n[[wall]]\nname = "
        "\"gate\"\npoints = [[0.1, 0.0], [0.1, 0.2]]\n";
    const Case c = LoadCaseString(
        head + "motion = { velocity = [0, \"1.5*min(t/0.05, 1)\"], stop = 0.2 }\n", "g.toml");
    EXPECT_EQ(c.sim.walls[1].motion.velocityFormula[1], "1.5*min(t/0.05, 1)");
    EXPECT_TRUE(c.sim.walls[1].motion.Moves());
    const std::string resolved = ResolvedToml(c);
    EXPECT_NE(resolved.find("\"1.5*min(t/0.05, 1)\""), std::string::npos) << resolved;
    EXPECT_EQ(ResolvedToml(LoadCaseString(resolved, "r.toml")), resolved);
    // Numbers stay a constant velocity (the exact closed-form path of before).
    const Case n = LoadCaseString(head + "motion = { velocity = [0.0, 1.5] }\n", "g.toml");
    EXPECT_FALSE(n.sim.walls[1].motion.HasFormula());
    EXPECT_EQ(n.sim.walls[1].motion.velocity, Vec2(0, 1.5));
    std::string e =
        testing::CaseErrorOf(head + "motion = { velocity = [0, \"1.5*(t\"] }\n", "g.toml");
    EXPECT_NE(e.find("wall[1].motion.velocity"), std::string::npos) << e;
    EXPECT_NE(e.find("does not parse"), std::string::npos) << e;
    e = testing::CaseErrorOf(head + "motion = { velocity = [0, \"1.5*s\"] }\n", "g.toml");
    EXPECT_NE(e.find("does not parse"), std::string::npos) << e;
    e = testing::CaseErrorOf(head +
                                 "motion = { velocity = [0, \"sqrt(0.1-t)\"] }\n[time]\n"
                                 "end = 0.5\n",
                             "g.toml");
    EXPECT_NE(e.find("not finite"), std::string::npos) << e;
    e = testing::CaseErrorOf(head +
                                 "motion = { velocity = [0, \"10*t\"] }\n[time]\nend = 1.0\n"
                                 "[domain]\nlower = [-0.1, -0.1]\nupper = [0.6, 1.0]\n",
                             "g.toml");
    EXPECT_NE(e.find("out of the domain"), std::string::npos) << e;
}

// A gate whose velocity is a formula moves its particles by the formula's path, and a run
// restored mid-way places it to the bit (the restart suite's MovingGate covers the constant).
TEST(WallPath, GateWithAFormulaMovesItsParticlesAlongThePath) {
    SimulationSettings s;
    s.particles.spacing = 0.01;
    s.fluidBlocks.push_back({"water", Vec2(0, 0), Vec2(0.1, 0.1), 1000.0});
    s.walls.push_back({"tank", {Vec2(0, 0.3), Vec2(0, 0), Vec2(0.5, 0)}, true});
    WallPolyline gate;
    gate.name = "gate";
    gate.points = {Vec2(0.1, 0), Vec2(0.1, 0.2)};
    gate.motion.velocityFormula = {"", "1.5*min(t/0.05, 1)"};
    gate.motion.stop = 0.06;
    s.walls.push_back(gate);
    Simulation sim(s);
    const ParticleArrays& p = sim.Particles();
    std::vector<Vec2> x0 = p.x;
    while (sim.Time() < 0.08 - 1e-12) ASSERT_EQ(sim.Step(0.08 - sim.Time()), StepOk);
    const Real lift = 0.0375 + 1.5 * 0.01;  // the ramp, then 10 ms at 1.5 m/s
    int moved = 0;
    for (std::size_t i = 0; i < x0.size(); ++i) {
        if (p.group[i] != 1 || p.Type(i) == ParticleType::Fluid) continue;
        EXPECT_NEAR(p.x[i].y() - x0[i].y(), lift, 1e-12);
        ++moved;
    }
    EXPECT_GT(moved, 0);
    EXPECT_NEAR(sim.Settings().walls[1].points[1].y(), 0.2 + lift, 1e-12);
}

}  // namespace
}  // namespace nigori

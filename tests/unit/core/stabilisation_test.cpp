// DS, particle shifting and the guards alone (isph.md §10.2; Lind et al. 2012).
#include "core/stabilisation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/time_step.h"
#include "tests/support/stage_setup.h"

namespace nigori {
namespace {

constexpr Real kD0 = 0.01;

/// A closed box (lid at 0.2 m) filled with water on the lattice: every fluid particle has the
/// lattice n0, and every fluid particle moves at u0.
testing::StageSetup FilledBox(bool ds, bool shifting, const Vec2& u0 = Vec2(0.1, 0.05)) {
    SimulationSettings s;
    s.particles.spacing = kD0;
    s.fluidBlocks.push_back({"water", Vec2(0, 0), Vec2(0.2, 0.2), 1000.0});
    s.walls.push_back(
        {"box", {Vec2(0, 0.2), Vec2(0, 0), Vec2(0.2, 0), Vec2(0.2, 0.2), Vec2(0, 0.2)}, true});
    s.scheme.ds = ds;
    s.scheme.dsZone = DsZone::Everywhere;  // a closed box has no free surface
    s.scheme.shifting = shifting;
    testing::StageSetup setup(s);
    for (std::size_t i = 0; i < setup.p.Size(); ++i)
        if (setup.p.Type(i) == ParticleType::Fluid) setup.p.u[i] = u0;
    return setup;
}

Real MaxFluidMove(const ParticleArrays& before, const ParticleArrays& after) {
    Real m = 0;
    for (std::size_t i = 0; i < before.Size(); ++i)
        if (before.Type(i) == ParticleType::Fluid)
            m = std::max(m, (after.x[i] - before.x[i]).norm());
    return m;
}

TEST(Stabilisation, UniformLatticeStaysPut) {
    const Real dt = 1e-3;
    for (const bool shifting : {false, true}) {
        testing::StageSetup setup = FilledBox(!shifting, shifting);
        const ParticleArrays before = setup.p;
        Stabilisation st;
        st.Apply(setup.Context(), setup.domain, setup.p.x, setup.p, dt);
        EXPECT_LT(MaxFluidMove(before, setup.p), 1e-12 * kD0) << "shifting " << shifting;
        for (std::size_t i = 0; i < before.Size(); ++i) {
            EXPECT_EQ(setup.p.type[i], before.type[i]);
            if (before.Type(i) == ParticleType::Fluid) {
                EXPECT_LT((setup.p.u[i] - before.u[i]).norm(), 1e-9);
            }
        }
    }
}

TEST(Stabilisation, DsPushesACloseParticleBack) {
    testing::StageSetup setup = FilledBox(true, false, Vec2::Zero());
    ParticleArrays& p = setup.p;
    const std::size_t i = setup.FluidNearest(Vec2(0.105, 0.105));
    const std::size_t j = setup.FluidNearest(Vec2(0.115, 0.105));  // right neighbour
    const Vec2 site = p.x[i];
    p.x[i] += Vec2(0.3 * kD0, 0);  // 0.7 d0 from j, inside d_DS = 0.9 d0
    setup.Rebuild();
    const Vec2 xi = p.x[i], xj = p.x[j];
    Stabilisation st;
    const Real dt = 1e-3;
    st.Stabilise(setup.Context(), p.x, p, dt);
    EXPECT_LT((p.x[i] - site).norm(), (xi - site).norm());  // i moves back to its site
    EXPECT_GT((p.x[j] - p.x[i]).norm(), (xj - xi).norm());  // the pair is pushed apart
    EXPECT_LT(p.u[i].x(), 0);                               // along -x, with a velocity
    EXPECT_NEAR(p.u[i].y(), 0, 1e-12);
    // Momentum: equal and opposite kicks (both fluid, same C_DS).
    EXPECT_NEAR(p.u[i].x() + p.u[j].x(), 0, 1e-9 * std::abs(p.u[i].x()));
}

// The default scheme.ds_zone = boundaries: DS kicks a close pair near the free surface (the
// top row flagged, as the projection flags it) or next to a wall, and leaves one deep in the
// interior alone; free_surface leaves the one next to the wall alone too.
TEST(Stabilisation, DsByDefaultActsOnlyNearTheFreeSurfaceAndTheWalls) {
    const auto kickAt = [](Real y, DsZone where) {
        testing::StageSetup setup = FilledBox(true, false, Vec2::Zero());
        setup.settings.scheme.dsZone = where;
        ParticleArrays& p = setup.p;
        for (std::size_t k = 0; k < p.Size(); ++k)
            p.surface[k] = p.Type(k) == ParticleType::Fluid && p.x[k].y() > 0.19;
        const std::size_t i = setup.FluidNearest(Vec2(0.105, y));
        p.x[i] += Vec2(0.3 * kD0, 0);  // 0.7 d0 from its right neighbour
        setup.Rebuild();
        Stabilisation st;
        st.Stabilise(setup.Context(), p.x, p, 1e-3);
        return p.u[i].x();
    };
    const DsZone byDefault = SchemeSettings{}.dsZone;
    EXPECT_EQ(byDefault, DsZone::Boundaries);
    EXPECT_LT(kickAt(0.175, byDefault), 0);  // two rows below the flagged top row: pushed back
    EXPECT_LT(kickAt(0.015, byDefault), 0);  // the second row above the floor: pushed back
    EXPECT_EQ(kickAt(0.105, byDefault), 0);  // 9.5 spacings from surface and walls: left alone
    EXPECT_LT(kickAt(0.175, DsZone::FreeSurface), 0);
    EXPECT_EQ(kickAt(0.015, DsZone::FreeSurface), 0);
    EXPECT_EQ(kickAt(0.105, DsZone::FreeSurface), 0);
    EXPECT_LT(kickAt(0.105, DsZone::Everywhere), 0);
}

// scheme.ds_time = fixed: the same spring for any dt. At dt = tau it is Tsuruta's kick; at
// dt = tau / 2 its velocity kick is (dt / tau)^2 = 1/4 of Tsuruta's at that dt.
TEST(Stabilisation, DsFixedTimeIsTheSpringOfTheStillFluidStep) {
    SimulationSettings probe;
    probe.particles.spacing = kD0;
    const Real tau = FeedbackTimeScale(probe, probe.scheme.dsTime, kD0, 1e-9);
    probe.scheme.dsTime = FeedbackTime::Fixed;
    const Real fixedTau = FeedbackTimeScale(probe, probe.scheme.dsTime, kD0, 1e-9);
    EXPECT_EQ(tau, 1e-9);  // Step: tau = dt
    EXPECT_NEAR(fixedTau,
                std::min(probe.time.maxDt,
                         probe.time.gravityNumber * std::sqrt(kD0 / probe.fluid.gravity.norm())),
                1e-15);
    EXPECT_EQ(FeedbackTimeScale(probe, probe.scheme.dsTime, kD0, 2 * fixedTau),
              2 * fixedTau);  // never below dt

    auto kick = [&](FeedbackTime mode, Real dt) {
        testing::StageSetup setup = FilledBox(true, false, Vec2::Zero());
        setup.settings.scheme.dsTime = mode;
        ParticleArrays& p = setup.p;
        const std::size_t i = setup.FluidNearest(Vec2(0.105, 0.105));
        p.x[i] += Vec2(0.3 * kD0, 0);
        setup.Rebuild();
        Stabilisation st;
        st.Stabilise(setup.Context(), p.x, p, dt);
        return p.u[i].x();
    };
    const Real stepAtTau = kick(FeedbackTime::Step, fixedTau);
    EXPECT_LT(stepAtTau, 0);
    EXPECT_NEAR(kick(FeedbackTime::Fixed, fixedTau), stepAtTau, 1e-12 * std::abs(stepAtTau));
    const Real stepAtHalf = kick(FeedbackTime::Step, fixedTau / 2);
    EXPECT_NEAR(stepAtHalf, 2 * stepAtTau, 1e-9 * std::abs(stepAtTau));
    EXPECT_NEAR(kick(FeedbackTime::Fixed, fixedTau / 2), stepAtHalf / 4,
                1e-9 * std::abs(stepAtTau));
}

// scheme.ds_time / density_time = flow: tau is the step at time.cfl = scheme.feedback_cfl,
// at most the still fluid's, never below dt.
TEST(Stabilisation, FlowFeedbackTimeIsTheStepAtTheFeedbackCfl) {
    SimulationSettings s;
    s.scheme.feedbackCfl = 0.2;
    const Real still = FeedbackTimeScale(s, FeedbackTime::Fixed, kD0, 1e-6);
    EXPECT_NEAR(FeedbackTimeScale(s, FeedbackTime::Flow, kD0, 1e-6, 1.0), 0.2 * kD0 / 1.0, 1e-15);
    EXPECT_EQ(FeedbackTimeScale(s, FeedbackTime::Flow, kD0, 3e-3, 1.0), 3e-3);    // never below dt
    EXPECT_EQ(FeedbackTimeScale(s, FeedbackTime::Flow, kD0, 1e-6, 0.0), still);   // at rest
    EXPECT_EQ(FeedbackTimeScale(s, FeedbackTime::Flow, kD0, 1e-6, 1e-3), still);  // slow flow
    // At time.cfl = feedback_cfl a CFL-set step is tau: Tsuruta's DS, whatever the speed.
    for (const Real u : {0.5, 2.0})
        EXPECT_NEAR(FeedbackTimeScale(s, FeedbackTime::Flow, kD0, 0.2 * kD0 / u, u), 0.2 * kD0 / u,
                    1e-15);
}

TEST(Stabilisation, ShiftingMovesAPerturbedParticleBack) {
    testing::StageSetup setup = FilledBox(false, true);
    ParticleArrays& p = setup.p;
    const std::size_t i = setup.FluidNearest(Vec2(0.105, 0.105));
    const Vec2 site = p.x[i];
    p.x[i] += Vec2(0.2 * kD0, 0.1 * kD0);
    setup.Rebuild();
    const Vec2 xi = p.x[i];
    Stabilisation st;
    st.Shift(setup.Context(), p, 1e-2);
    EXPECT_LT((p.x[i] - site).norm(), (xi - site).norm());
    // The shift is capped at shifting_max d0.
    EXPECT_LE((p.x[i] - xi).norm(), setup.settings.scheme.shiftingMax * kD0 * (1 + 1e-12));
}

TEST(Stabilisation, GuardsPutBackAndRetire) {
    testing::StageSetup setup = FilledBox(false, false);
    ParticleArrays& p = setup.p;
    const std::size_t a = setup.FluidNearest(Vec2(0.105, 0.005));
    const std::size_t b = setup.FluidNearest(Vec2(0.155, 0.105));
    p.x[a] = Vec2(0.105, -0.004);  // crossed the floor
    p.u[a] = Vec2(0.2, -0.3);
    p.x[b] = setup.domain.upper + Vec2(0.1, 0);  // left the domain
    p.p[b] = 5;
    Stabilisation::GuardWalls(setup.Context(), setup.domain, p);
    EXPECT_NEAR(p.x[a].y(), 0.25 * kD0, 1e-12);
    EXPECT_NEAR(p.x[a].x(), 0.105, 1e-12);
    EXPECT_NEAR((p.u[a] - Vec2(0.2, 0)).norm(), 0, 1e-12);  // wall-normal velocity removed
    EXPECT_EQ(p.Type(a), ParticleType::Fluid);
    EXPECT_EQ(p.Type(b), ParticleType::Retired);
    EXPECT_EQ(p.u[b], Vec2::Zero());
    EXPECT_EQ(p.p[b], 0);
}

// Past the open end of a polyline no side is solid: fluid that flows under a lifted gate (a
// vertical wall whose lower end is above the floor) is not put back in front of it. Beside the
// gate's face, behind it, it still is.
TEST(Stabilisation, GuardLetsFluidPastAnOpenEnd) {
    SimulationSettings s;
    s.particles.spacing = kD0;
    s.fluidBlocks.push_back({"water", Vec2(0, 0), Vec2(0.1, 0.1), 1000.0});
    s.walls.push_back({"tank", {Vec2(0, 0.2), Vec2(0, 0), Vec2(0.3, 0), Vec2(0.3, 0.2)}, true});
    // Upwards: the solid lies on the right (x > 0.1), its open lower end 2 cm above the floor.
    s.walls.push_back({"gate", {Vec2(0.1, 0.02), Vec2(0.1, 0.2)}, true});
    testing::StageSetup setup(s);
    ParticleArrays& p = setup.p;
    const std::size_t under = setup.FluidNearest(Vec2(0.095, 0.015));
    const std::size_t behind = setup.FluidNearest(Vec2(0.095, 0.055));
    p.x[under] = Vec2(0.102, 0.015);   // under the gate's end, on its solid side's line
    p.x[behind] = Vec2(0.102, 0.055);  // beside the face, behind it
    Stabilisation::GuardWalls(setup.Context(), setup.domain, p);
    EXPECT_EQ(p.x[under], Vec2(0.102, 0.015));
    EXPECT_NEAR(p.x[behind].x(), 0.1 - 0.25 * kD0, 1e-12);
}

TEST(Stabilisation, NearSurfaceRings) {
    testing::StageSetup setup = FilledBox(false, false);
    ParticleArrays& p = setup.p;
    const Real re = setup.kernel.Support();
    for (std::size_t i = 0; i < p.Size(); ++i)
        p.surface[i] = p.Type(i) == ParticleType::Fluid && p.x[i].y() > 0.19;
    std::vector<std::uint8_t> mark, next;
    for (int rings = 0; rings <= 2; ++rings) {
        NearSurface(setup.Context(), p, rings, mark, next);
        for (std::size_t i = 0; i < p.Size(); ++i) {
            if (p.Type(i) != ParticleType::Fluid) {
                EXPECT_EQ(mark[i], 0);
                continue;
            }
            // Within `rings` supports of the top row (y = 0.195): here rows d0 apart and
            // r_e = 2.4 d0, so ring k reaches the rows less than k r_e below it.
            const Real below = 0.195 - p.x[i].y();
            const bool expected = below < 1e-9 || below < rings * re - 1e-9;
            EXPECT_EQ(mark[i] != 0, expected) << "rings " << rings << " y " << p.x[i].y();
        }
    }
}

/// Moves each fluid particle by a deterministic disorder of a fifth of d0.
void Disorder(ParticleArrays& p) {
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        const Vec2 x = p.x[i];
        p.x[i] += 0.2 * kD0 * Vec2(std::sin(1e3 * x.y() + 3 * x.x()), std::cos(7e2 * x.x()));
    }
}

/// The disordered box in a simple shear u = (shear y, 0), heavy water (1 %) below y = 0.1 m
/// if layered, with scheme.shifting_velocity = mode.
testing::StageSetup ShearedBox(ShiftingVelocity mode, Real shear, bool layered) {
    testing::StageSetup setup = FilledBox(false, true);
    setup.settings.scheme.shiftingVelocity = mode;
    ParticleArrays& p = setup.p;
    for (std::size_t i = 0; i < p.Size(); ++i)
        if (layered && p.Type(i) == ParticleType::Fluid) p.rho[i] = p.x[i].y() < 0.1 ? 1010 : 1000;
    Disorder(p);
    for (std::size_t i = 0; i < p.Size(); ++i) p.u[i] = Vec2(shear * p.x[i].y(), 0);
    setup.Rebuild();
    return setup;
}

/// A disordered box with C = c(x, y) smooth; returns the box after one Shift.
testing::StageSetup ShiftedSmoothC(ShiftingConcentration mode, Real& before, Real& after,
                                   Real& moved) {
    testing::StageSetup setup = FilledBox(false, true);
    setup.settings.scheme.shiftingConcentration = mode;
    ParticleArrays& p = setup.p;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        const Vec2 x = p.x[i];
        p.c[i] = 0.01 + 0.005 * std::sin(20 * x.x()) * std::cos(15 * x.y());
    }
    Disorder(p);
    setup.Rebuild();
    before = after = moved = 0;
    std::vector<Real> c0 = p.c;
    for (std::size_t i = 0; i < p.Size(); ++i)
        if (p.Type(i) == ParticleType::Fluid) before += p.c[i];
    Stabilisation st;
    st.Shift(setup.Context(), p, 1e-2);
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        after += p.c[i];
        moved = std::max(moved, std::abs(p.c[i] - c0[i]));
    }
    return setup;
}

TEST(Stabilisation, ShiftingCorrectsConcentrationAndKeepsTheTotal) {
    Real before, after, moved;
    ShiftedSmoothC(ShiftingConcentration::Taylor, before, after, moved);
    EXPECT_GT(moved, 1e-7);                      // C was corrected
    EXPECT_NEAR(after, before, 1e-13 * before);  // the sediment total is kept
    ShiftedSmoothC(ShiftingConcentration::Carried, before, after, moved);
    EXPECT_EQ(moved, 0);
    EXPECT_EQ(after, before);
}

TEST(Stabilisation, ShiftingVelocityTaylorOrCarried) {
    // A disordered box in a simple shear u = (S y, 0): with "taylor" a shifted particle takes
    // the shear's velocity at its new place, u_x += S dr_y (the GC gradient is exact for a
    // linear field); with "carried" it keeps its own, bit for bit.
    const Real shear = 2.0;  // 1/s
    for (const ShiftingVelocity mode : {ShiftingVelocity::Taylor, ShiftingVelocity::Carried}) {
        testing::StageSetup setup = ShearedBox(mode, shear, false);
        ParticleArrays& p = setup.p;
        const ParticleArrays before = p;
        Stabilisation st;
        st.Shift(setup.Context(), p, 1e-2);
        Real moved = 0, worst = 0;
        int interior = 0;
        for (std::size_t i = 0; i < p.Size(); ++i) {
            if (p.Type(i) != ParticleType::Fluid) continue;
            moved = std::max(moved, (p.x[i] - before.x[i]).norm());
            if (mode == ShiftingVelocity::Carried) {
                EXPECT_EQ(p.u[i], before.u[i]);
                continue;
            }
            // Away from the walls, where the GC gradient sees a full neighbourhood.
            const Vec2 x = before.x[i];
            if (std::min({x.x(), x.y(), 0.2 - x.x(), 0.2 - x.y()}) < 4 * kD0) continue;
            ++interior;
            worst = std::max(worst, (p.u[i] - Vec2(shear * p.x[i].y(), 0)).norm());
        }
        EXPECT_GT(moved, 1e-3 * kD0);  // the particles were shifted
        if (mode == ShiftingVelocity::Taylor) {
            EXPECT_GT(interior, 0);
            EXPECT_LT(worst, 1e-9) << "u at the new position, m/s";
        }
    }
}

TEST(Stabilisation, ShiftingCarriesVelocityAcrossInteriorInterfacesByDefault) {
    // The same sheared, disordered box, heavy water (1 %) below y = 0.1 m: by default
    // (interfaces_carried) a shifted particle at the interior interface keeps its u, one in
    // water of one density takes the shear's u at its new place; "taylor" corrects both.
    const Real shear = 2.0;  // 1/s
    for (const ShiftingVelocity mode :
         {ShiftingVelocity::InterfacesCarried, ShiftingVelocity::Taylor}) {
        EXPECT_EQ(SchemeSettings{}.shiftingVelocity, ShiftingVelocity::InterfacesCarried);
        testing::StageSetup setup = ShearedBox(mode, shear, true);
        ParticleArrays& p = setup.p;
        const ParticleArrays before = p;
        Stabilisation st;
        st.Shift(setup.Context(), p, 1e-2);
        const Real re = setup.Context().kernel.Support();
        int atInterface = 0, away = 0;
        for (std::size_t i = 0; i < p.Size(); ++i) {
            if (p.Type(i) != ParticleType::Fluid || p.x[i] == before.x[i]) continue;
            const Vec2 x = before.x[i];
            if (std::min({x.x(), x.y(), 0.2 - x.x(), 0.2 - x.y()}) < 4 * kD0) continue;
            const Vec2 taylor(shear * p.x[i].y(), 0);
            if (std::abs(x.y() - 0.1) < kD0) {
                ++atInterface;
                if (mode == ShiftingVelocity::InterfacesCarried)
                    EXPECT_EQ(p.u[i], before.u[i]) << "y " << x.y();
                else
                    EXPECT_LT((p.u[i] - taylor).norm(), 1e-9) << "y " << x.y();
            } else if (std::abs(x.y() - 0.1) > 2 * re) {
                ++away;
                EXPECT_LT((p.u[i] - taylor).norm(), 1e-9) << "y " << x.y();
            }
        }
        EXPECT_GT(atInterface, 0);
        EXPECT_GT(away, 0);
    }
}

TEST(Stabilisation, ShiftingKeepsParticlesOnTheirSideOfASharpInterface) {
    // Heavy water (C such that rho = 1300) below y = 0.1, light above; a particle just below
    // the interface pushed towards a neighbour: with "tangential" its shift keeps to the
    // interface, with "full" it goes back down across it.
    for (const ShiftingInterface mode : {ShiftingInterface::Tangential, ShiftingInterface::Full}) {
        testing::StageSetup setup = FilledBox(false, true);
        setup.settings.scheme.shiftingInterface = mode;
        ParticleArrays& p = setup.p;
        for (std::size_t i = 0; i < p.Size(); ++i)
            if (p.Type(i) == ParticleType::Fluid && p.x[i].y() < 0.1) p.rho[i] = 1300;
        const std::size_t i = setup.FluidNearest(Vec2(0.105, 0.095));
        p.x[i] += Vec2(0.2 * kD0, 0.2 * kD0);
        setup.Rebuild();
        const Vec2 xi = p.x[i];
        Stabilisation st;
        st.Shift(setup.Context(), p, 1e-2);
        const Vec2 d = p.x[i] - xi;
        EXPECT_GT(d.norm(), 0);
        if (mode == ShiftingInterface::Tangential) {
            // No part along grad rho at i, which is within a degree of -y (i is displaced).
            EXPECT_LT(std::abs(d.y()), 0.05 * d.norm());
        } else {
            EXPECT_LT(d.y(), -0.3 * d.norm());  // back down towards its site
        }
    }
}

}  // namespace
}  // namespace nigori

namespace nigori {
namespace {

// scheme.shifting_surface (density_currents.md §4): the surface row of a thin layer on a floor
// (a surge tip) is left where it is with "fixed"; with "tangential" the particle at the tip
// is shifted along the surface towards the tip's end, i.e. ahead, which is what ran the
// dam-break surge ahead of the experiments.
TEST(Stabilisation, ShiftingLeavesTheSurfaceRowWhereItIs) {
    for (const ShiftingSurface mode : {ShiftingSurface::Fixed, ShiftingSurface::Tangential}) {
        SimulationSettings s;
        s.particles.spacing = kD0;
        s.fluidBlocks.push_back({"tip", Vec2(0, 0), Vec2(0.1, 0.03), 1000.0});
        s.walls.push_back({"floor", {Vec2(-0.05, 0), Vec2(0.2, 0)}, true});
        s.scheme.ds = false;
        s.scheme.shifting = true;
        s.scheme.shiftingSurface = mode;
        testing::StageSetup setup(s);
        ParticleArrays& p = setup.p;
        // The top row and the two columns at either end are the free surface.
        for (std::size_t i = 0; i < p.Size(); ++i) {
            if (p.Type(i) != ParticleType::Fluid) continue;
            p.u[i] = Vec2(0.5, 0);
            p.surface[i] = p.x[i].y() > 0.02 || p.x[i].x() < 0.02 || p.x[i].x() > 0.08;
        }
        const std::size_t tip = setup.FluidNearest(Vec2(0.095, 0.025));
        const ParticleArrays before = p;
        Stabilisation st;
        st.Shift(setup.Context(), p, 1e-2);
        Real surfaceMove = 0, interiorMove = 0;
        for (std::size_t i = 0; i < p.Size(); ++i) {
            if (p.Type(i) != ParticleType::Fluid) continue;
            const Real move = (p.x[i] - before.x[i]).norm();
            Real& largest = before.surface[i] ? surfaceMove : interiorMove;
            largest = std::max(largest, move);
            if (mode == ShiftingSurface::Fixed && before.surface[i]) {
                EXPECT_EQ(p.x[i], before.x[i]) << i;
                EXPECT_EQ(p.u[i], before.u[i]) << i;
            }
        }
        if (mode == ShiftingSurface::Fixed) {
            EXPECT_EQ(surfaceMove, 0);
            EXPECT_GT(interiorMove, 0);  // the row below still shifts
        } else {
            EXPECT_GT(p.x[tip].x(), before.x[tip].x());  // the tip particle goes ahead
        }
    }
}

}  // namespace
}  // namespace nigori

// Diagnostics, probes and volumes on constructed particle sets (probes.h).
#include "core/probes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/support/stage_setup.h"
#include "tests/support/test_cases.h"

namespace nigori {
namespace {

constexpr Real kD0 = 0.01;

/// A flat floor y = 0 from x = 0 to 1 (solid below), a wall particle row at y = -d0/2 and a
/// fluid layer of `rows` rows above it from x = 0 to xEnd.
struct Bed {
    SimulationSettings s;
    WendlandKernel kernel{1.2 * kD0};
    LatticeReference lattice = ComputeLatticeReference(kernel, kD0);
    ParticleArrays p;
    DomainBox domain{Vec2(-0.2, -0.2), Vec2(1.2, 0.5), {}};
    NeighbourGrid grid;

    Bed(Real xEnd, int rows) {
        s.particles.spacing = kD0;
        s.walls.push_back({"floor", {Vec2(0, 0), Vec2(1, 0)}, true});
        ResolveAutomatic(lattice, s);
        for (int a = 0; a < 100; ++a)
            p.Add(Vec2((a + 0.5) * kD0, -0.5 * kD0), ParticleType::Wall, 1000, 0);
        for (int b = 0; b < rows; ++b)
            for (int a = 0; (a + 0.5) * kD0 < xEnd; ++a)
                p.Add(Vec2((a + 0.5) * kD0, (b + 0.5) * kD0), ParticleType::Fluid, 1000, 1);
    }
    void Rebuild() { BuildNeighbours(p, domain, p.x, kernel.Support(), grid); }
    ProbeContext Context() const { return ProbeContext{s, kernel, lattice, domain}; }
};

TEST(Probes, Volumes) {
    Bed bed(0.3, 2);
    ParticleArrays& p = bed.p;
    Real c = 0, dep = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) == ParticleType::Fluid) {
            p.c[i] = 0.001 * (i % 7);
            c += p.c[i];
        } else {
            p.deposit[i] = 1e-6 * (i % 5);
            dep += p.deposit[i];
        }
    }
    p.Add(Vec2(0.5, 0.5), ParticleType::Dummy, 1000, 0);
    p.deposit.back() = 1;  // dummies hold no deposit of their own: not counted
    p.Add(Vec2(2, 2), ParticleType::Retired, 1000, 1);
    p.c.back() = 0.25;
    EXPECT_NEAR(SuspendedVolume(p, kD0), c * kD0 * kD0, 1e-15);
    EXPECT_NEAR(DepositedVolume(p), dep, 1e-15);
    EXPECT_NEAR(RetiredVolume(p, kD0), 0.25 * kD0 * kD0, 1e-18);
}

TEST(Probes, CurrentFrontIgnoresLoneAndHighParticles) {
    Bed bed(0.3, 6);
    ParticleArrays& p = bed.p;
    for (std::size_t i = 0; i < p.Size(); ++i)
        if (p.Type(i) == ParticleType::Fluid) p.c[i] = p.x[i].x() < 0.2 ? 0.05 : 0;
    // Ahead of the current: a lone turbid particle on the bed, and turbid fluid high above it.
    p.Add(Vec2(0.6, 0.005), ParticleType::Fluid, 1000, 1);
    p.c.back() = 0.5;
    p.Add(Vec2(0.7, 0.2), ParticleType::Fluid, 1000, 1);
    p.c.back() = 0.5;
    p.Add(Vec2(0.71, 0.2), ParticleType::Fluid, 1000, 1);
    p.c.back() = 0.5;
    bed.Rebuild();
    ProbeSettings probe;
    probe.kind = ProbeKind::CurrentFront;
    probe.position = Vec2(0, 0);
    probe.threshold = 0.01;
    const Real front = CurrentFrontX(bed.Context(), probe, p, bed.grid);
    // The last turbid particle on the bed (x = 0.195, Shepard average about 0.025) plus d0/2.
    EXPECT_NEAR(front, 0.2, 1e-12);
    // The two turbid particles 0.2 m up are beyond the band (3 d0) of the wall, the one on
    // the bed ahead is alone: with the threshold above the near-bed concentration nothing
    // remains.
    probe.threshold = 0.06;
    EXPECT_TRUE(std::isnan(CurrentFrontX(bed.Context(), probe, p, bed.grid)));
    // Front passage against the reference.
    probe.threshold = 0.01;
    bed.s.probes = {probe};
    bed.s.diagnostics.frontReferenceX = 0.15;
    EXPECT_TRUE(FrontReachedReference(bed.Context(), p, bed.grid));
    bed.s.diagnostics.frontReferenceX = 0.35;
    EXPECT_FALSE(FrontReachedReference(bed.Context(), p, bed.grid));
}

TEST(Probes, MeasureAColumnAtRest) {
    testing::StageSetup setup(testing::Hydrostatic(0.02, 0.2, 0.2));
    ParticleArrays& p = setup.p;
    // Uniform pressure and a deposit on the floor in 0.05 <= x < 0.1.
    Real deposit = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        p.p[i] = 7;
        if (p.Type(i) == ParticleType::Wall && p.x[i].x() >= 0.05 && p.x[i].x() < 0.1) {
            p.deposit[i] = 1e-6;
            deposit += 1e-6;
        }
    }
    ProbeSettings dep;
    dep.kind = ProbeKind::Deposit;
    dep.name = "deposit";
    dep.xRange = Vec2(0.05, 0.1);
    setup.settings.probes.push_back(dep);
    ProbeSettings front;
    front.kind = ProbeKind::Front;
    front.name = "front";
    setup.settings.probes.push_back(front);
    const ProbeContext ctx{setup.settings, setup.kernel, setup.lattice, setup.domain};
    const Real initial = DepositedVolume(p) / 2;
    const Diagnostics d = Measure(ctx, initial, p);
    EXPECT_EQ(d.nFluid, 100);  // 10 x 10
    EXPECT_EQ(d.kineticEnergy, 0);
    EXPECT_NEAR(d.fluidVolume, 0.04, 1e-12);
    EXPECT_LT(d.maxDensityError, 1e-12);  // the interior is on the lattice
    EXPECT_NEAR(d.depositedVolume, deposit, 1e-18);
    EXPECT_NEAR(d.sedimentMassError, 1.0, 1e-12);  // twice the reference
    EXPECT_NEAR(d.sedimentMass, 3220 * deposit, 1e-12);
    ASSERT_EQ(d.probes.size(), 3u);
    EXPECT_EQ(d.probes[0].first, "p_bottom");
    EXPECT_NEAR(d.probes[0].second, 7, 1e-12);  // Shepard average of a constant
    EXPECT_NEAR(d.probes[1].second, 3220 * deposit, 1e-15);
    EXPECT_NEAR(d.probes[2].second, 0.2, 1e-12);  // right edge of the column
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) == ParticleType::Fluid && p.x[i].x() > 0.05 && p.x[i].x() < 0.15 &&
            p.x[i].y() < 0.15) {
            EXPECT_NEAR(p.n[i] / setup.lattice.n0, 1, 1e-12);
        }
    }
}

TEST(Probes, FluidFinite) {
    Bed bed(0.1, 1);
    EXPECT_TRUE(FluidFinite(bed.p));
    bed.p.p[0] = std::numeric_limits<Real>::quiet_NaN();  // a wall particle: not checked
    EXPECT_TRUE(FluidFinite(bed.p));
    // (Only a pressure: Eigen's allFinite() of a non-finite vector trips the FP traps.)
    bed.p.p.back() = std::numeric_limits<Real>::quiet_NaN();
    EXPECT_FALSE(FluidFinite(bed.p));
}

}  // namespace
}  // namespace nigori

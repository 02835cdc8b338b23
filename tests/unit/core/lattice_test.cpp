// Lattice references and the automatic settings derived from them (isph.md §2.3, §4.1,
// §9.5, §10.2-10.3).
#include "core/lattice.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/simulation.h"
#include "tests/support/stage_setup.h"
#include "tests/support/test_cases.h"

namespace nigori {
namespace {

/// A fluid-only square lattice of (2m + 1)^2 particles, the centre one at the origin.
ParticleArrays Lattice(Real d0, int m, std::size_t& centre) {
    ParticleArrays p;
    for (int a = -m; a <= m; ++a)
        for (int b = -m; b <= m; ++b) {
            if (a == 0 && b == 0) centre = p.Size();
            p.Add(Vec2(a * d0, b * d0), ParticleType::Fluid, 1000, 0);
        }
    return p;
}

TEST(Lattice, NumberDensityEqualsTheSumOnTheLattice) {
    const Real d0 = 0.01;
    for (Real ratio : {1.2, 1.5, 2.0}) {
        const WendlandKernel k(ratio * d0);
        const LatticeReference lat = ComputeLatticeReference(k, d0);
        EXPECT_EQ(lat.d0, d0);
        // n0 is what the number-density stage gives a particle inside a large lattice.
        std::size_t centre = 0;
        ParticleArrays p = Lattice(d0, 8, centre);
        NeighbourGrid g;
        const DomainBox box{Vec2(-0.1, -0.1), Vec2(0.1, 0.1), {}};
        BuildNeighbours(p, box, p.x, k.Support(), g);
        ComputeNumberDensity(k, g, p, p.x, p.n);
        EXPECT_NEAR(p.n[centre] / lat.n0, 1.0, 1e-13) << "h/d0 = " << ratio;
        // Direct sums over the particles: the MPS weights and the second row below a flat
        // surface (every particle at most one row above the centre).
        Real n0w = 0, second = 0, first = 0;
        Vec2 firstMoment = Vec2::Zero();
        Mat2 m0 = Mat2::Zero();
        for (std::size_t j = 0; j < p.Size(); ++j) {
            const Vec2 rji = p.x[j] - p.x[centre];
            const Real r = rji.norm();
            if (r >= k.Support()) continue;
            if (rji.y() <= 1.5 * d0) second += k.W(r);
            if (rji.y() <= 0.5 * d0) first += k.W(r), firstMoment += k.W(r) * rji;
            if (j == centre) continue;
            n0w += k.Support() / r - 1;
            m0 -= d0 * d0 * k.dWOverR(r) * rji * rji.transpose();
        }
        EXPECT_NEAR(lat.n0w / n0w, 1.0, 1e-13);
        EXPECT_NEAR(lat.nSecondRow / second, 1.0, 1e-13);
        EXPECT_NEAR(lat.nFirstRow / first, 1.0, 1e-13);
        EXPECT_NEAR(lat.firstRowOffset / (firstMoment.norm() / (first * d0)), 1.0, 1e-12);
        EXPECT_NEAR(lat.detM0 / m0.determinant(), 1.0, 1e-13);
        EXPECT_LT(lat.nSecondRow, lat.n0);
    }
    // det M0 is the square of the lattice gradient factor 0.964 (isph.md §2.2) at h = 1.2 d0.
    const LatticeReference lat = ComputeLatticeReference(WendlandKernel(1.2 * d0), d0);
    EXPECT_NEAR(lat.detM0, 0.964 * 0.964, 2e-3);
}

TEST(Lattice, AutomaticSettingsFollowTheLattice) {
    const Real d0 = 0.01;
    // beta: 0.97 up to h = 1.3 d0, else 0.025 below the second row (0.95 at 1.5, 0.90 at 2.0).
    const struct {
        Real ratio, beta, tol;
    } rows[] = {{1.2, 0.97, 0}, {1.3, 0.97, 0}, {1.5, 0.95, 0.01}, {2.0, 0.90, 0.01}};
    for (const auto& row : rows) {
        const LatticeReference lat = ComputeLatticeReference(WendlandKernel(row.ratio * d0), d0);
        SimulationSettings s;
        s.time.cfl = 0.2;
        ResolveAutomatic(lat, s);
        if (row.tol == 0) {
            EXPECT_EQ(s.freeSurface.beta, Real(0.97)) << "h/d0 = " << row.ratio;
        } else {
            EXPECT_NEAR(s.freeSurface.beta, row.beta, row.tol) << "h/d0 = " << row.ratio;
            EXPECT_EQ(s.freeSurface.beta, lat.nSecondRow / lat.n0 - Real(0.025));
        }
        EXPECT_EQ(s.scheme.dsThreshold, AutoDsThreshold);  // 0.9 d0, whatever the cfl
        EXPECT_EQ(s.scheme.dsCoefficient, 1 / lat.n0w);    // C_DS = 1 / n0w
    }
    // Values set by the case are kept.
    SimulationSettings s;
    s.freeSurface.beta = 0.8;
    s.scheme.dsThreshold = 0.7;
    s.scheme.dsCoefficient = 0.3;
    ResolveAutomatic(ComputeLatticeReference(WendlandKernel(1.2 * d0), d0), s);
    EXPECT_EQ(s.freeSurface.beta, Real(0.8));
    EXPECT_EQ(s.scheme.dsThreshold, Real(0.7));
    EXPECT_EQ(s.scheme.dsCoefficient, Real(0.3));
}

TEST(Lattice, SimulationUsesTheReferences) {
    const SimulationSettings s = testing::Hydrostatic(0.02, 0.2, 0.2);
    Simulation sim(s);
    testing::StageSetup setup(s);
    EXPECT_EQ(sim.N0(), setup.lattice.n0);
    EXPECT_EQ(sim.Lattice().detM0, setup.lattice.detM0);
    EXPECT_EQ(sim.Settings().freeSurface.beta, setup.settings.freeSurface.beta);
    EXPECT_EQ(sim.Settings().scheme.dsCoefficient, setup.settings.scheme.dsCoefficient);
}

}  // namespace
}  // namespace nigori

// Periodic boundaries (issue 17 item 3): Taylor-Green vortices against the analytic decay,
// plane Poiseuille flow against its steady profile, and a turbid channel whose particles cross
// the period (budget, volume, energy and determinism).
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "case/case_loader.h"
#include "core/probes.h"
#include "core/simulation.h"
#include "tests/support/periodic_flows.h"
#include "tests/support/test_cases.h"

namespace nigori {
namespace {

// Re = 100 at 50 x 50 particles: the decay within 2 % at t = 0.5 s and 4 % at 1 s (amplitude
// -0.93 % and -2.32 %, max |u| -0.77 % and -1.89 % measured). The slow suite refines to
// 100 x 100 (TaylorGreenSlow: -0.77 % and -1.56 %).
TEST(TaylorGreen, DecayFollowsTheAnalyticRate) {
    const testing::TaylorGreenErrors e = testing::RunTaylorGreen(0.02);
    EXPECT_LT(std::abs(e.amplitude[0]), 0.02);
    EXPECT_LT(std::abs(e.amplitude[1]), 0.04);
    EXPECT_LT(std::abs(e.maxSpeed[0]), 0.02);
    EXPECT_LT(std::abs(e.maxSpeed[1]), 0.04);
}

// Within 2 % of u_max at H/20 (1.05 % measured), converging from H/10 (2.76 %); H/40 (0.44 %)
// in the slow suite.
TEST(Poiseuille, SteadyProfileWithinTwoPercent) {
    const Real coarse = testing::PoiseuilleError(10);
    const Real fine = testing::PoiseuilleError(20);
    EXPECT_LT(fine, 0.02);
    EXPECT_LT(fine, 0.6 * coarse) << "the error should shrink under refinement";
}

// The initial pressure is solved (issue 17 item 2): a trial projection from the initial
// velocity gives the Taylor-Green pressure (rho / 4) (cos 4 pi x + cos 4 pi y) within 8 % rms
// (5.2 % measured at 50 x 50, 4.2 % at 25 x 25, 5.5 % at 100 x 100: the PPE's HL lattice sums,
// 0.960 of the Laplacian at h = 1.2 d0, put the pressure 4 % high at every spacing), and the
// particles and velocities are those of the case.
TEST(TaylorGreen, InitialPressureIsTheFlowsOwn) {
    const Case c = LoadCaseFile(testing::CasePath("taylor_green.toml"), {});
    const Simulation sim(c.sim);
    const ParticleArrays& p = sim.Particles();
    double sp = 0, sa = 0, n = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        sp += p.p[i];
        sa += 250 * (std::cos(4 * Pi * p.x[i].x()) + std::cos(4 * Pi * p.x[i].y()));
        n += 1;
    }
    double err = 0, norm = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        const double exact =
            250 * (std::cos(4 * Pi * p.x[i].x()) + std::cos(4 * Pi * p.x[i].y())) - sa / n;
        err += (p.p[i] - sp / n - exact) * (p.p[i] - sp / n - exact);
        norm += exact * exact;
        // Still on the lattice, at the case's velocity.
        const Real ux = std::sin(2 * Pi * p.x[i].x()) * std::cos(2 * Pi * p.x[i].y());
        EXPECT_NEAR(p.u[i].x(), ux, 1e-12);
    }
    const double rms = std::sqrt(err / norm);
    std::printf("  taylor_green initial pressure: rms error %.2f %% of the analytic field\n",
                100 * rms);
    EXPECT_LT(rms, 0.08);
}

/// The turbid channel of PeriodicTurbidChannel, run `steps` steps with `threads` threads.
struct ChannelRun {
    std::uint64_t hash = 0;
    int crossed = 0;  ///< fluid particles that came back through x = 0
    Real maxMassError = 0;
    int fluid0 = 0, fluid = 0;
    Real minX = 1, maxX = -1;
};

ChannelRun RunChannel(int threads, int steps) {
    const int previous = omp_get_max_threads();
    omp_set_num_threads(threads);
    ChannelRun r;
    Simulation sim(testing::PeriodicTurbidChannel());
    const ParticleArrays& p = sim.Particles();
    std::vector<Real> x0;
    for (std::size_t i = 0; i < p.Size(); ++i) x0.push_back(p.x[i].x());
    r.fluid0 = sim.NumFluid();
    for (int s = 0; s < steps; ++s) {
        const StepStatus st = sim.Step();
        EXPECT_EQ(st, StepOk) << DescribeStepStatus(st);
        r.maxMassError = std::max(r.maxMassError, sim.Diagnose().sedimentMassError);
    }
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        if (p.x[i].x() < x0[i] - 0.05) ++r.crossed;
        r.minX = std::min(r.minX, p.x[i].x());
        r.maxX = std::max(r.maxX, p.x[i].x());
    }
    r.fluid = sim.NumFluid();
    r.hash = sim.StateHash();
    omp_set_num_threads(previous);
    return r;
}

// Particles leave through x = 0.1 m and come back at x = 0: none is lost, all stay inside
// [0, 0.1), the sediment budget holds to round-off, and 1 and 2 threads agree bit for bit.
TEST(Periodic, TurbidChannelCrossesThePeriodExactly) {
    const ChannelRun one = RunChannel(1, 60);
    const ChannelRun two = RunChannel(2, 60);
    EXPECT_GT(one.crossed, 20) << "the flow should carry particles across the period";
    EXPECT_EQ(one.fluid, one.fluid0);
    EXPECT_GE(one.minX, 0);
    EXPECT_LT(one.maxX, 0.1);
    EXPECT_LT(one.maxMassError, 1e-12);
    EXPECT_EQ(one.hash, two.hash);
}

// Still water at rest in a periodic channel with a free surface stays at rest: the images
// complete every kernel sum across x = 0 and x = L, so no particle near the boundary feels a
// gap.
TEST(Periodic, StillWaterAcrossThePeriodStaysAtRest) {
    SimulationSettings s = testing::PeriodicTurbidChannel();
    s.fluidBlocks[0].velocity = {"", ""};
    s.fluidBlocks[0].concentration = 0;
    s.sediment.model = SettlingModelKind::None;
    Simulation sim(s);
    const Diagnostics d0 = sim.Diagnose();
    EXPECT_LT(d0.maxDensityError, 1e-12);
    testing::RunTo(sim, 0.2);
    const ParticleArrays& p = sim.Particles();
    Real umax = 0;
    for (std::size_t i = 0; i < p.Size(); ++i)
        if (p.Type(i) == ParticleType::Fluid) umax = std::max(umax, p.u[i].norm());
    const Real scale = std::sqrt(9.81 * 0.05);
    EXPECT_LT(umax, 1e-3 * scale) << "max |u| = " << umax << " m/s";
}

}  // namespace
}  // namespace nigori

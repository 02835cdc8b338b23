// B8 (turbidity.md §5): full-depth Boussinesq lock exchange, front Froude number. Slow: about
// 20 s of simulated time with 4000 particles.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "case/case_loader.h"
#include "core/simulation.h"
#include "tests/support/fit.h"

namespace nigori {
namespace {

// B8: full-depth Boussinesq lock exchange (cases/lock_exchange.toml): front Froude number
// U / sqrt(g' H) from the current_front probe over the constant-speed phase.
TEST(LockExchange, B8FrontFroudeNumber) {
    const Case c = LoadCaseFile(testing::CasePath("lock_exchange.toml"), {});
    Simulation sim(c.sim);
    const Real H = 0.2;
    const Real rhoLock = c.sim.fluid.rho0 + (c.sim.sediment.rhoS - c.sim.fluid.rho0) *
                                                c.sim.fluidBlocks[0].concentration;
    const Real gPrime =
        c.sim.fluid.gravity.norm() * (rhoLock - c.sim.fluid.rho0) / c.sim.fluid.rho0;
    std::vector<Real> ts, xs;
    const Real every = 0.1;
    Real front = 0;
    for (Real next = every; next <= c.sim.time.end + 1e-9 && front < 1.3; next += every) {
        while (sim.Time() < next - 1e-12) {
            const StepStatus st = sim.Step(next - sim.Time());
            ASSERT_EQ(st, StepOk) << DescribeStepStatus(st);
        }
        front = sim.Diagnose().probes.at(0).second;
        if (front >= 0.5 && front <= 1.2) {
            ts.push_back(sim.Time());
            xs.push_back(front);
        }
    }
    ASSERT_GE(ts.size(), 10u) << "the front did not cross x = 0.5 .. 1.2 m by t = " << sim.Time()
                              << " s (front at " << front << " m)";
    const Real U = testing::Slope(ts, xs);
    const Real fr = U / std::sqrt(gPrime * H);
    std::printf(
        "lock exchange: g' = %.4f m/s^2, U = %.4f m/s over x = 0.5 .. 1.2 m (t = %.1f .. "
        "%.1f s), Fr = %.3f\n",
        gPrime, U, ts.front(), ts.back(), fr);
    EXPECT_GE(fr, 0.42);
    EXPECT_LE(fr, 0.52);
}

}  // namespace
}  // namespace nigori

// Slow checks (ctest label "slow", run by ./tools/test --all).
#include <gtest/gtest.h>

#include <cmath>

#include "core/simulation.h"
#include "tests/support/test_cases.h"

namespace nigori {
namespace {

TEST(DamBreakSlow, CarriesOnToTwoSecondsAtFinerSpacing) {
    const Real L = 0.146;
    Simulation sim(testing::DamBreakClosed(40, L));
    const int nFluid = sim.NumFluid();
    const Real d0 = sim.Settings().particles.spacing;
    while (sim.Time() < 2.0) {
        const StepStatus st = sim.Step();
        ASSERT_EQ(st & (NonFinite | TimeStepTooSmall), 0u) << "t = " << sim.Time();
    }
    EXPECT_EQ(sim.NumFluid(), nFluid);
    const auto& p = sim.Particles();
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        EXPECT_GT(p.x[i].x(), -0.25 * d0);
        EXPECT_LT(p.x[i].x(), 4 * L + 0.25 * d0);
        EXPECT_GT(p.x[i].y(), -0.25 * d0);
    }
}

}  // namespace
}  // namespace nigori

// scheme.list_skin (an ensemble's members): a wider neighbour list changes the order of each
// particle's sums and nothing else, so two runs that differ in it agree to round-off.
#include <gtest/gtest.h>

#include <algorithm>

#include "core/simulation.h"
#include "tests/support/test_cases.h"

namespace nigori {
namespace {

TEST(ListSkin, AWiderListChangesOnlyTheRoundOff) {
    const auto run = [](Real skin) {
        SimulationSettings s = testing::DamBreak(20);
        s.scheme.listSkin = skin;
        Simulation sim(s);
        for (int k = 0; k < 20; ++k) EXPECT_EQ(sim.Step(), StepOk);
        return std::make_pair(sim.Particles().x, sim.StateHash());
    };
    const auto [x0, hash0] = run(0);
    const auto [x1, hash1] = run(0.3);
    ASSERT_EQ(x0.size(), x1.size());
    Real worst = 0;
    for (std::size_t i = 0; i < x0.size(); ++i) worst = std::max(worst, (x0[i] - x1[i]).norm());
    // 20 steps of a surge, d0 = 7.3 mm: round-off grows, but stays far below a spacing.
    EXPECT_LT(worst, 1e-9) << "positions differ by " << worst << " m";
    // And a wider list did reorder the sums (else the members would be one run).
    EXPECT_NE(hash0, hash1);
}

}  // namespace
}  // namespace nigori

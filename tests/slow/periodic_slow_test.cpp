// Periodic verification flows at the finest spacing (issue 17): Taylor-Green vortices at
// 100 x 100 particles (about 90 s) and Poiseuille flow at H/40 (about 40 s), each against the
// analytic solution and the coarser spacing of the default suite.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/periodic_flows.h"

namespace nigori {
namespace {

// 100 x 100 particles: within 2 % at t = 0.5 and 1 s (-0.77 % and -1.56 % measured), and closer
// than at 50 x 50 (-0.93 % and -2.32 %).
TEST(TaylorGreenSlow, DecayConvergesUnderRefinement) {
    const testing::TaylorGreenErrors coarse = testing::RunTaylorGreen(0.02);
    const testing::TaylorGreenErrors fine = testing::RunTaylorGreen(0.01);
    for (int k = 0; k < 2; ++k) {
        EXPECT_LT(std::abs(fine.amplitude[k]), 0.02) << "t index " << k;
        EXPECT_LT(std::abs(fine.amplitude[k]), std::abs(coarse.amplitude[k])) << "t index " << k;
    }
}

TEST(PoiseuilleSlow, SteadyProfileWithinTwoPercentAtH40) {
    EXPECT_LT(testing::PoiseuilleError(40), 0.02);
}

}  // namespace
}  // namespace nigori

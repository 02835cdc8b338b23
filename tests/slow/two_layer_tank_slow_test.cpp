// Issue 14's two-layer tank at rest: a heavy layer under light water, each 0.25 m deep, the
// jump one spacing sharp (1 cm), flat, for ten buoyancy periods 2 pi sqrt(H / g') (H = 0.5 m,
// g' = g (rho_heavy - rho_light) / rho_mean). max|u| must stay below 0.01 sqrt(g' H) and fall:
// the largest speed of the second half no larger than that of the first.
//
// Measured 2026-12-25 (eleventh stop) with the interface viscosity (scheme.interface_viscosity
// = 0.1, the default): 1 % passes, max|u| 1.21e-4 m/s over the first half (the start), 3.56e-5
// over the second (bound 2.21e-3). 30 % stays 30 times below its bound but does not fall:
// 3.77e-4 over the first half, 3.80e-4 over the second (bound 1.13e-2), a slow motion that
// starts where the jump meets the left side wall (0.1 mm/s at 3.5 s, moving along the
// interface at about 1 cm/s) and levels off near 4e-4 m/s; the same tank periodic along x falls
// (Hydrostatic.SharpThirtyPercentJumpIsDampedByTheInterfaceViscosity).
// Without the interface viscosity both failed: 1 % 6.0e-2 m/s at 112 s, 30 % 7.8e-2 at 25.5 s.
// The motion was then a particle-scale oscillation of the rows beside the jump (their rms u and
// v 1e-2 m/s, their row means a tenth of that; no heavy particle rises above the jump) that grew
// by e every 10.6 s at 1 % and 2 s at 30 % (a rate of about 0.03 sqrt(g' / d0)), the same without
// side walls, with half the time step and at 5 mm. Its cause: across the jump the discrete
// forces are not conservative (a stiffness probe finds the couplings of a pair across a 30 % jump
// 13-37 % antisymmetric, against 0.05 % in water of one density): docs/research/b8-lock-exchange,
// ninth and eleventh stops.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "tests/support/layered_tank.h"

namespace nigori {
namespace {

/// Runs the tank with the heavy layer at rhoHeavy for ten buoyancy periods and checks the
/// bound and the fall.
void ExpectTankAtRest(Real rhoHeavy) {
    const Real H = 0.5, gPrime = testing::LayeredTankReducedGravity(rhoHeavy);
    const Real period = 2 * 3.14159265358979 * std::sqrt(H / gPrime);
    const Real tEnd = 10 * period, bound = 0.01 * std::sqrt(gPrime * H);
    const std::vector<Real> speeds = testing::LayeredTankSpeeds(rhoHeavy, tEnd);
    ASSERT_GE(speeds.size(), 4u);
    const auto worst = std::max_element(speeds.begin(), speeds.end());
    const Real worstAt = 0.5 * static_cast<Real>(worst - speeds.begin() + 1);
    const testing::HalvesMax h = testing::MaxOverHalves(speeds);
    std::printf(
        "two-layer tank %.0f / 1000 kg/m^3, ten periods (%.1f s): max|u| %.2e m/s over the "
        "first half, %.2e over the second, largest %.2e at %.1f s (bound %.2e)\n",
        rhoHeavy, tEnd, h.first, h.second, *worst, worstAt, bound);
    EXPECT_LT(*worst, bound) << "at t = " << worstAt << " s";
    EXPECT_LE(h.second, h.first);
}

TEST(TwoLayerTankSlow, OnePercentRestsForTenBuoyancyPeriods) { ExpectTankAtRest(1010); }

TEST(TwoLayerTankSlow, ThirtyPercentRestsForTenBuoyancyPeriods) { ExpectTankAtRest(1300); }

}  // namespace
}  // namespace nigori

// Issue 14's two-layer tank at rest: a heavy layer under light water, each 0.25 m deep, the
// jump one spacing sharp (1 cm), flat, for ten buoyancy periods 2 pi sqrt(H / g') (H = 0.5 m,
// g' = g (rho_heavy - rho_light) / rho_mean). max|u| must stay below 0.01 sqrt(g' H) and fall:
// the largest speed of the second half no larger than that of the first.
//
// Measured 2026-12-25 (eleventh stop), both pass: 1 % max|u| 1.21e-4 m/s over the first half
// (the start), 3.38e-5 over the second (bound 2.21e-3); 30 % 1.21e-4 and 1.17e-4 (bound
// 1.13e-2). Two changes made them pass: the path density's corner ties (a diagonal pair across
// the jump got one side's density; Projection.PathDensityAcrossALatticeJumpIsTheMeanAndMirror-
// Symmetric), whose fix alone lets the 30 % tank rest when periodic along x, and the interface
// viscosity (scheme.interface_viscosity), which damps the motion that still starts where the
// jump meets a side wall (Hydrostatic.SharpThirtyPercentJumpIsDampedByTheInterfaceViscosity).
// Before both failed: 1 % 6.0e-2 m/s at 112 s, 30 % 7.8e-2 at 25.5 s.
// The motion was then a particle-scale oscillation of the rows beside the jump (their rms u and
// v 1e-2 m/s, their row means a tenth of that; no heavy particle rises above the jump) that grew
// by e every 10.6 s at 1 % and 2 s at 30 % (a rate of about 0.03 sqrt(g' / d0)), the same without
// side walls, with half the time step and at 5 mm. The ninth stop read it as forces that are
// not conservative across the jump (a pair's couplings 13-37 % antisymmetric there, 0.05 % in
// water of one density); the eleventh found most of the asymmetry, and most of the growth, in
// the corner ties (12.3 % left): docs/research/b8-lock-exchange, ninth and eleventh stops.
// At 5 mm (twelfth stop) the 30 % tank: 1.40e-4 and 8.84e-5 m/s. The twelfth stop also found
// what starts the walled tank without the interface viscosity: a diagonal pair across the jump
// whose segment runs along the bisector of the other diagonal pair (docs/research/b8-lock-
// exchange, twelfth stop).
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
void ExpectTankAtRest(Real rhoHeavy, Real spacing = 0.01) {
    const Real H = 0.5, gPrime = testing::LayeredTankReducedGravity(rhoHeavy);
    const Real period = 2 * 3.14159265358979 * std::sqrt(H / gPrime);
    const Real tEnd = 10 * period, bound = 0.01 * std::sqrt(gPrime * H);
    const std::vector<Real> speeds =
        testing::LayeredTankSpeeds(rhoHeavy, tEnd, {.spacing = spacing});
    ASSERT_GE(speeds.size(), 4u);
    const auto worst = std::max_element(speeds.begin(), speeds.end());
    const Real worstAt = 0.5 * static_cast<Real>(worst - speeds.begin() + 1);
    const testing::HalvesMax h = testing::MaxOverHalves(speeds);
    std::printf(
        "two-layer tank %.0f / 1000 kg/m^3, d0 %.0f mm, ten periods (%.1f s): max|u| %.2e m/s "
        "over the first half, %.2e over the second, largest %.2e at %.1f s (bound %.2e)\n",
        rhoHeavy, 1e3 * spacing, tEnd, h.first, h.second, *worst, worstAt, bound);
    EXPECT_LT(*worst, bound) << "at t = " << worstAt << " s";
    EXPECT_LE(h.second, h.first);
}

TEST(TwoLayerTankSlow, OnePercentRestsForTenBuoyancyPeriods) { ExpectTankAtRest(1010); }

TEST(TwoLayerTankSlow, ThirtyPercentRestsForTenBuoyancyPeriods) { ExpectTankAtRest(1300); }

/// The same at the second spacing, 5 mm (the jump still one spacing sharp).
TEST(TwoLayerTankSlow, ThirtyPercentRestsForTenBuoyancyPeriodsAtFiveMillimetres) {
    ExpectTankAtRest(1300, 0.005);
}

}  // namespace
}  // namespace nigori

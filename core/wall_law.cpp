// The smooth-wall log law (isph.md §12.3, turbidity.md §2.4).
#include "wall_law.h"

#include <cmath>

namespace nigori {

WallFriction SmoothWallFriction(Real ut, Real y, Real nu, Real kappa, Real logE) {
    if (ut <= 0 || y <= 0) return {};
    const Real viscous = std::sqrt(nu * ut / y);
    if (y * viscous / nu < 11) return {viscous, false};
    // Fixed point of u = kappa ut / ln(E y u / nu), from the viscous value (converges fast:
    // the log varies slowly).
    Real utau = viscous;
    for (int it = 0; it < 30; ++it) {
        const Real next = kappa * ut / std::log(logE * y * utau / nu);
        const bool done = std::abs(next - utau) <= Real(1e-12) * utau;
        utau = next;
        if (done) break;
    }
    const Real yPlus = y * utau / nu;
    if (yPlus < 11) return {viscous, false};
    return {utau, yPlus >= 11};
}

Real FrictionVelocity(Real ut, Real y, Real nu, Real kappa, Real logE) {
    return SmoothWallFriction(ut, y, nu, kappa, logE).uTau;
}

}  // namespace nigori

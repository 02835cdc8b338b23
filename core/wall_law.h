#pragma once
/// The smooth-wall log law, shared by the k-epsilon wall functions (isph.md §12.3) and the
/// bed shear of pick-up (turbidity.md §2.4).
#include "base.h"

namespace nigori {

/// Friction velocity of the smooth-wall log law u_t / u_tau = ln(E y u_tau / nu) / kappa at
/// wall distance y (m) for the tangential speed ut (m/s).
struct WallFriction {
    Real uTau = 0;  ///< m/s: the log-law value, else the viscous one sqrt(nu u_t / y)
    /// The log law applies (y+ = y u_tau / nu >= 11 before and after the fixed point); false
    /// in the viscous sublayer and where y+ is not a number (nu = 0: uTau is then NaN too).
    bool logLayer = false;
};

/// The log law solved by the fixed point u <- kappa ut / ln(E y u / nu) from the viscous value
/// (at most 30 iterations, stopping at a relative change <= 1e-12); {0, false} for ut <= 0 or
/// y <= 0.
WallFriction SmoothWallFriction(Real ut, Real y, Real nu, Real kappa, Real logE);

/// u_tau (m/s) of the smooth-wall log law, or of the viscous sublayer u_tau^2 = nu u_t / y
/// where y+ = y u_tau / nu < 11: SmoothWallFriction(...).uTau.
Real FrictionVelocity(Real ut, Real y, Real nu, Real kappa, Real logE);

}  // namespace nigori

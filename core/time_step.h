#pragma once
/// Time-step limits shared by the stages (isph.md §13).
#include <cmath>
#include <limits>

#include "kernel.h"
#include "settings.h"

namespace nigori {

/// s, the explicit diffusion limit viscous_number h^2 / D for a diffusivity D (m^2/s);
/// +inf (no limit) for D <= 0.
inline Real DiffusionTimeStep(const TimeSettings& t, const WendlandKernel& k, Real diffusivity) {
    return diffusivity > 0 ? t.viscousNumber * k.H() * k.H() / diffusivity
                           : std::numeric_limits<Real>::infinity();
}

/// s, dt evened out towards a stop dtCap (s) away (0: none): the stop itself if it is within
/// dt, else the stop split into the fewest equal steps no longer than dt. Every step up to a
/// stop then has the same length, within a few per cent of dt: the 1/dt and 1/dt^2 terms of
/// the source (HS at r*, ECS, density relaxation) and DS kick the flow wherever the step
/// changes, and the old rule (the last two steps halved) put a kick into every output. In a
/// still tank it left max|u| = 4.4e-3 m/s at the output times against 2.7e-5 m/s with equal
/// steps (docs/research/b8-lock-exchange).
inline Real EvenOut(Real dt, Real dtCap) {
    if (!(dtCap > 0)) return dt;
    if (dtCap <= dt) return dtCap;
    // 1e-9: a stop that is a whole number of steps away (up to rounding) takes that number.
    const Real steps = std::ceil(dtCap / dt - Real(1e-9));
    return dtCap / steps;
}

}  // namespace nigori

#pragma once
/// Time-step limits shared by the stages (isph.md §13).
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
/// dt, half of it if within 2 dt (a sliver step would blow up the 1/dt and 1/dt^2 terms of the
/// source (ECS, density relaxation) and of DS), else dt.
inline Real EvenOut(Real dt, Real dtCap) {
    if (dtCap > 0 && dtCap <= dt) return dtCap;
    if (dtCap > 0 && dtCap < 2 * dt) return Real(0.5) * dtCap;
    return dt;
}

}  // namespace nigori

#pragma once
/// Issue 14's two-layer tank at rest, shared by the default and the slow suites: a heavy layer
/// under light water (1000 kg/m^3), each 0.25 m deep in the 0.5 m hydrostatic tank, the jump
/// one spacing sharp (1 cm unless LayeredTankOptions::spacing says otherwise).
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "core/simulation.h"
#include "tests/support/test_cases.h"

namespace nigori::testing {

/// m/s^2, g' = g (rho_heavy - rho_light) / rho_mean of the tank.
inline Real LayeredTankReducedGravity(Real rhoHeavy) {
    return 9.81 * (rhoHeavy - 1000) / (0.5 * (rhoHeavy + 1000));
}

/// How the tank is run: its side walls or none (periodic along x, the bed only), and the
/// scheme's options that the tests compare.
struct LayeredTankOptions {
    PairDensity pair = PairDensity::Path;
    bool periodic = false;
    Real interfaceViscosity = SchemeSettings{}.interfaceViscosity;
    Real spacing = 0.01;  ///< m, d0
};

/// The tank's largest fluid speed (m/s), sampled every 0.5 s up to tEnd; the samples end at a
/// non-finite step (a failure).
inline std::vector<Real> LayeredTankSpeeds(Real rhoHeavy, Real tEnd,
                                           const LayeredTankOptions& o = {}) {
    SimulationSettings s = Hydrostatic(o.spacing, 0.5);
    s.fluidBlocks = {{"heavy", Vec2(0, 0), Vec2(0.5, 0.25), rhoHeavy},
                     {"light", Vec2(0, 0.25), Vec2(0.5, 0.5), 1000.0}};
    s.scheme.pairDensity = o.pair;
    s.scheme.interfaceViscosity = o.interfaceViscosity;
    if (o.periodic) {
        s.walls = {{"bed", {Vec2(0, 0), Vec2(0.5, 0)}, true}};
        s.domain.automatic = false;
        s.domain.lower = Vec2(0, -0.1);
        s.domain.upper = Vec2(0.5, 0.8);
        s.domain.periodicX = true;
    }
    Simulation sim(s);
    std::vector<Real> speeds;
    for (Real next = 0.5; next <= tEnd + 1e-9; next += 0.5) {
        while (sim.Time() < next - 1e-9) {
            if (sim.Step() & NonFinite) {
                ADD_FAILURE() << "non-finite at t = " << sim.Time() << " s";
                return speeds;
            }
        }
        Real umax = 0;
        const auto& p = sim.Particles();
        for (std::size_t i = 0; i < p.Size(); ++i)
            if (p.Type(i) == ParticleType::Fluid) umax = std::max(umax, p.u[i].norm());
        speeds.push_back(umax);
    }
    return speeds;
}

/// The largest of the first and of the second half of the samples (the check that the motion
/// falls: second <= first).
struct HalvesMax {
    Real first = 0, second = 0;
};
inline HalvesMax MaxOverHalves(const std::vector<Real>& speeds) {
    HalvesMax h;
    for (std::size_t k = 0; k < speeds.size(); ++k) {
        Real& half = 2 * k < speeds.size() ? h.first : h.second;
        half = std::max(half, speeds[k]);
    }
    return h;
}

}  // namespace nigori::testing

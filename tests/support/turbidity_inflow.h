#pragma once
/// cases/turbidity_inflow.toml run as shipped (with overrides) for the default suite's budget
/// check and the slow suite's front against Britter & Linden (1980).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "case/case_loader.h"
#include "core/simulation.h"
#include "tests/support/fit.h"
#include "tests/support/step_to.h"

namespace nigori::testing {

struct InflowRun {
    std::vector<Real> time, front;  ///< s; m, the current_front probe (NaN before a current)
    Real worstSedimentError = 0;    ///< largest |sediment_mass_error| of the diagnostics rows
    Real worstVolumeError = 0;      ///< m^2/m, largest |volume_error|
    std::int64_t inflowParticles = 0;
    Real deposited = 0;  ///< m^3/m at the end
    std::uint64_t hash = 0;
    bool ok = true;        ///< every step StepOk
    Real g = 0, flux = 0;  ///< m/s^2, the inflow's g'; m^2/s, its volume flux
};

/// Runs the case to `end` s with overrides, a diagnostics row every 0.1 s.
inline InflowRun RunTurbidityInflow(Real end, const std::vector<std::string>& overrides) {
    const Case c = LoadCaseFile(CasePath("turbidity_inflow.toml"), overrides);
    Simulation sim(c.sim);
    InflowRun r;
    const InletSettings& in = c.sim.inlets.at(0);
    const Real d0 = c.sim.particles.spacing;
    r.flux = in.FullSpeed(d0) * in.Columns(d0) * d0;
    const Real rho0 = c.sim.fluid.rho0;
    const Real rhoIn = rho0 + (c.sim.sediment.rhoS - rho0) * in.concentration;
    r.g = c.sim.fluid.gravity.norm() * (rhoIn - rho0) / rho0;
    const auto column = [](const Diagnostics& d, const std::string& name) {
        for (const auto& [key, value] : d.openBoundary)
            if (key == name) return value;
        for (const auto& [key, value] : d.probes)
            if (key == name) return value;
        return Real(NAN);
    };
    for (int k = 1; k * Real(0.1) <= end + 1e-9; ++k) {
        if (!StepTo(sim, k * Real(0.1))) {
            r.ok = false;
            return r;
        }
        const Diagnostics d = sim.Diagnose();
        r.worstSedimentError = std::max(r.worstSedimentError, std::abs(d.sedimentMassError));
        r.worstVolumeError = std::max(r.worstVolumeError, std::abs(column(d, "volume_error")));
        r.time.push_back(sim.Time());
        r.front.push_back(column(d, "current_front_x"));
    }
    r.inflowParticles = sim.Counters().inflowParticles;
    r.deposited = sim.DepositedVolume();
    r.hash = sim.StateHash();
    return r;
}

/// m/s, least-squares slope of the front x against t over the rows with x in [x0, x1]; NaN
/// with fewer than 3 such rows.
inline Real FrontSpeed(const InflowRun& r, Real x0, Real x1) {
    std::vector<Real> t, x;
    for (std::size_t i = 0; i < r.time.size(); ++i) {
        // No current yet is NaN: tested first (an ordered compare of NaN raises FE_INVALID).
        if (std::isnan(r.front[i]) || r.front[i] < x0 || r.front[i] > x1) continue;
        t.push_back(r.time[i]);
        x.push_back(r.front[i]);
    }
    return t.size() < 3 ? Real(NAN) : Slope(t, x);
}

}  // namespace nigori::testing

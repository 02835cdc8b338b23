#pragma once
/// The periodic verification flows (issue 17), shared by the default and the slow suites:
/// Taylor-Green vortices (cases/taylor_green.toml) and plane Poiseuille flow
/// (cases/poiseuille.toml) at a given spacing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "case/case_loader.h"
#include "core/simulation.h"
#include "tests/support/fit.h"
#include "tests/support/test_cases.h"

namespace nigori::testing {

/// Runs sim to time t (landing on it).
inline void RunTo(Simulation& sim, Real t) {
    while (sim.Time() < t - 1e-12) {
        const StepStatus st = sim.Step(t - sim.Time());
        ASSERT_EQ(st, StepOk) << DescribeStepStatus(st) << " at t = " << sim.Time();
    }
}

struct TaylorGreenErrors {
    Real amplitude[2] = {0, 0};  ///< sqrt(KE / KE0) / exact - 1 at t = 0.5 and 1 s
    Real maxSpeed[2] = {0, 0};   ///< max |u| / exact - 1 at t = 0.5 and 1 s
};

inline TaylorGreenErrors RunTaylorGreen(Real d0) {
    const Case c = LoadCaseFile(testing::CasePath("taylor_green.toml"),
                                {"particles.spacing=" + std::to_string(d0)});
    Simulation sim(c.sim);
    const ParticleArrays& p = sim.Particles();
    const Real re = 1 / c.sim.fluid.nu;  // U = L = 1
    const Real ke0 = sim.Energy().now.kinetic;
    TaylorGreenErrors e;
    const Real times[2] = {0.5, 1.0};
    for (int k = 0; k < 2; ++k) {
        RunTo(sim, times[k]);
        const Real exact = std::exp(-8 * Pi * Pi * times[k] / re);
        Real umax = 0;
        for (std::size_t i = 0; i < p.Size(); ++i)
            if (p.Type(i) == ParticleType::Fluid) umax = std::max(umax, p.u[i].norm());
        e.amplitude[k] = std::sqrt(sim.Energy().now.kinetic / ke0) / exact - 1;
        e.maxSpeed[k] = umax / exact - 1;
        std::printf(
            "  taylor_green d0 = %.4f m, t = %.1f s: amplitude %+.2f %%, max |u| %+.2f %%\n", d0,
            times[k], 100 * e.amplitude[k], 100 * e.maxSpeed[k]);
    }
    return e;
}

/// Largest |u - u_exact| / u_max over the fluid of the Poiseuille case at t = 1 s (steady).
inline Real PoiseuilleError(int rowsAcross) {
    const Real h = 1e-3;
    const Case c = LoadCaseFile(testing::CasePath("poiseuille.toml"),
                                {"particles.spacing=" + std::to_string(h / rowsAcross)});
    Simulation sim(c.sim);
    RunTo(sim, c.sim.time.end);
    const ParticleArrays& p = sim.Particles();
    const Real f = c.sim.fluid.gravity.x(), nu = c.sim.fluid.nu;
    const Real umax = f * h * h / (8 * nu);
    Real worst = 0, vmax = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        const Real y = p.x[i].y();
        const Real exact = f / (2 * nu) * y * (h - y);
        worst = std::max(worst, std::abs(p.u[i].x() - exact) / umax);
        vmax = std::max(vmax, std::abs(p.u[i].y()) / umax);
        EXPECT_GT(y, 0);
        EXPECT_LT(y, h);
    }
    std::printf("  poiseuille H/%d: max |u - u_exact| = %.2f %% of u_max, max |v| = %.1e u_max\n",
                rowsAcross, 100 * worst, vmax);
    return worst;
}

}  // namespace nigori::testing

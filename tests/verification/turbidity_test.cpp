// Turbidity verification (turbidity.md §5): B2 settling column, B4 Gaussian diffusion, B6
// conservation, homogeneous k-epsilon decay.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "case/case_loader.h"
#include "core/sediment.h"
#include "core/simulation.h"
#include "tests/support/fit.h"
#include "tests/support/test_cases.h"

namespace nigori {
namespace {

/// Height of the top interface of the settling column: the level where the row-averaged
/// concentration of the central half of the column crosses C0 / 2 (the highest crossing).
Real InterfaceHeight(const Simulation& sim, Real width, Real c0) {
    const ParticleArrays& p = sim.Particles();
    const Real d0 = sim.Settings().particles.spacing;
    std::vector<Real> sum(200, 0), cnt(200, 0);
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        if (p.x[i].x() < 0.25 * width || p.x[i].x() > 0.75 * width) continue;
        const auto row = static_cast<std::size_t>(std::clamp(p.x[i].y() / d0, 0.0, 199.0));
        sum[row] += p.c[i];
        cnt[row] += 1;
    }
    for (std::size_t r = 199; r > 0; --r) {
        if (cnt[r - 1] == 0) continue;
        const Real below = sum[r - 1] / cnt[r - 1];
        const Real above = cnt[r] > 0 ? sum[r] / cnt[r] : 0;
        if (below >= 0.5 * c0 && above < 0.5 * c0)
            return (static_cast<Real>(r) - 0.5 + (below - 0.5 * c0) / (below - above)) * d0;
    }
    return 0;
}

struct ColumnResult {
    Real interfaceSpeed = 0;  ///< m/s, fitted
    Real bedFlux = 0;         ///< m/s, solids volume per bed area and time, fitted
    Real expectedSpeed = 0;   ///< m/s
    Real finalDepositRatio = 0;
    Real maxBudgetError = 0;
};

ColumnResult RunColumn(const char* model) {
    const Case c = LoadCaseFile(testing::CasePath("settling_column.toml"),
                                {std::string("sediment.model=") + model});
    Simulation sim(c.sim);
    const SimulationSettings& s = c.sim;
    const Real width = 0.05, h0 = 0.1, c0 = s.fluidBlocks[0].concentration;
    const SettlingModelKind kind = s.sediment.model;
    Real w = SettlingSpeed(s.sediment.d50, s.sediment.rhoS, s.fluid.rho0, s.fluid.nu,
                           s.fluid.gravity.norm(), EffectiveDrag(s.sediment, kind));
    if (kind == SettlingModelKind::Model2) w *= std::pow(1 - c0, s.sediment.hinderedExponent);
    ColumnResult r;
    r.expectedSpeed = w;
    const Real tSettle = h0 / w;
    const Real total = c0 * h0 * width;
    std::vector<Real> ts, hs, deps;
    const Real every = 0.1, tEnd = 1.6 * tSettle;
    for (Real next = every; next <= tEnd + 1e-9; next += every) {
        while (sim.Time() < next - 1e-12) {
            const StepStatus st = sim.Step(next - sim.Time());
            EXPECT_EQ(st, StepOk) << DescribeStepStatus(st);
            if (st != StepOk) return r;
        }
        const Diagnostics d = sim.Diagnose();
        r.maxBudgetError = std::max(r.maxBudgetError, std::abs(d.sedimentMassError));
        if (sim.Time() >= 0.15 * tSettle && sim.Time() <= 0.6 * tSettle) {
            ts.push_back(sim.Time());
            hs.push_back(InterfaceHeight(sim, width, c0));
            deps.push_back(d.depositedVolume / width);
        }
        r.finalDepositRatio = d.depositedVolume / total;
    }
    r.interfaceSpeed = -testing::Slope(ts, hs);
    r.bedFlux = testing::Slope(ts, deps);
    std::printf(
        "settling column %s: interface %.4f mm/s (expected %.4f, %+.2f%%), bed flux %.4e m/s "
        "(expected %.4e, %+.2f%%), deposit at %.1f s: %.6f of C0 H0, max |budget error| %.1e\n",
        model, 1e3 * r.interfaceSpeed, 1e3 * w, 100 * (r.interfaceSpeed / w - 1), r.bedFlux, c0 * w,
        100 * (r.bedFlux / (c0 * w) - 1), tEnd, r.finalDepositRatio, r.maxBudgetError);
    return r;
}

// B2: hindered settling (Model-2) and constant settling (Model-1) in a closed column.
TEST(SettlingColumn, B2Model2HinderedInterfaceAndBedFlux) {
    const ColumnResult r = RunColumn("model_2");
    EXPECT_NEAR(r.interfaceSpeed, r.expectedSpeed, 0.05 * r.expectedSpeed);
    EXPECT_NEAR(r.bedFlux, 0.135 * r.expectedSpeed, 0.03 * 0.135 * r.expectedSpeed);
    EXPECT_LT(r.maxBudgetError, 1e-12);
    EXPECT_GT(r.finalDepositRatio, 0.99);
}

TEST(SettlingColumn, B2Model1ConstantInterfaceAndBedFlux) {
    const ColumnResult r = RunColumn("model_1");
    EXPECT_NEAR(r.interfaceSpeed, r.expectedSpeed, 0.05 * r.expectedSpeed);
    EXPECT_NEAR(r.bedFlux, 0.135 * r.expectedSpeed, 0.03 * 0.135 * r.expectedSpeed);
    EXPECT_LT(r.maxBudgetError, 1e-12);
    EXPECT_GT(r.finalDepositRatio, 0.99);
}

/// A square blob of fluid without walls or gravity (stays at rest).
SimulationSettings Blob(Real d0, Real size) {
    SimulationSettings s;
    s.particles.spacing = d0;
    s.fluid.gravity = Vec2::Zero();
    s.fluidBlocks.push_back({"blob", Vec2(0, 0), Vec2(size, size), 1000.0});
    return s;
}

// B4: a Gaussian spreads as sigma^2 = sigma0^2 + 2 D t (constant D, no settling).
TEST(Diffusion, B4GaussianSpreads) {
    SimulationSettings s = Blob(0.005, 0.3);
    const Real D = 4e-4, sigma0 = 0.02, tEnd = 0.5;
    s.sediment.model = SettlingModelKind::None;
    s.sediment.diffusivity = D;
    Simulation sim(s);
    ParticleArrays& p = sim.Particles();
    const Vec2 centre(0.15, 0.15);
    for (std::size_t i = 0; i < p.Size(); ++i)
        p.c[i] = 0.01 * std::exp(-(p.x[i] - centre).squaredNorm() / (2 * sigma0 * sigma0));
    auto moments = [&](Real& var, Real& peak) {
        Real m0 = 0, mx = 0, my = 0;
        peak = 0;
        for (std::size_t i = 0; i < p.Size(); ++i) {
            m0 += p.c[i];
            mx += p.c[i] * p.x[i].x();
            my += p.c[i] * p.x[i].y();
            peak = std::max(peak, p.c[i]);
        }
        const Vec2 mean(mx / m0, my / m0);
        Real m2 = 0;
        for (std::size_t i = 0; i < p.Size(); ++i) m2 += p.c[i] * (p.x[i] - mean).squaredNorm();
        var = m2 / m0 / 2;  // per direction
    };
    Real var0, peak0;
    moments(var0, peak0);
    const Real total0 = sim.SuspendedVolume();
    while (sim.Time() < tEnd - 1e-12) ASSERT_EQ(sim.Step(tEnd - sim.Time()), StepOk);
    Real var, peak;
    moments(var, peak);
    const Real expected = var0 + 2 * D * tEnd;
    std::printf(
        "gaussian diffusion: sigma^2 %.4e -> %.4e (expected %.4e, %+.2f%%); peak ratio "
        "%.4f (expected %.4f)\n",
        var0, var, expected, 100 * (var / expected - 1), peak / peak0, var0 / expected);
    EXPECT_NEAR(var, expected, 0.05 * expected);
    EXPECT_NEAR(peak / peak0, var0 / expected, 0.05 * var0 / expected);
    EXPECT_NEAR(sim.SuspendedVolume(), total0, 1e-12 * total0);
}

/// Sediment budget (suspended + deposited + retired) over a turbid dam break.
Real MaxBudgetError(SettlingModelKind model, bool turbulence, bool pickup) {
    SimulationSettings s = testing::DamBreakClosed(20);
    s.fluidBlocks[0].concentration = 0.1;
    s.sediment.model = model;
    s.sediment.pickup.enabled = pickup;
    if (turbulence) s.turbulence.model = TurbulenceModelKind::KEpsilon;
    Simulation sim(s);
    Real worst = 0;
    for (int k = 0; k < 300; ++k) {
        const StepStatus st = sim.Step();
        EXPECT_EQ(st, StepOk) << DescribeStepStatus(st);
        if (k % 20 == 19) worst = std::max(worst, std::abs(sim.Diagnose().sedimentMassError));
    }
    const Diagnostics d = sim.Diagnose();
    EXPECT_GT(d.depositedVolume, 0);
    for (std::size_t i = 0; i < sim.Particles().Size(); ++i) {
        EXPECT_GE(sim.Particles().c[i], 0) << i;
        EXPECT_GE(sim.Particles().deposit[i], 0) << i;
    }
    std::printf("budget %s%s%s: max |error| %.2e after %.3f s, deposited %.3e m^3/m\n",
                SettlingModelName(model), turbulence ? " + k-epsilon" : "",
                pickup ? " + pick-up" : "", worst, sim.Time(), d.depositedVolume);
    return worst;
}

// B6: sum V C + sum deposit is conserved to round-off (pair transfers cancel exactly).
TEST(SedimentBudget, B6ConservedWithoutPickup) {
    EXPECT_LT(MaxBudgetError(SettlingModelKind::Model2, true, false), 1e-12);
    EXPECT_LT(MaxBudgetError(SettlingModelKind::Model1, false, false), 1e-12);
}

TEST(SedimentBudget, ConservedWithPickup) {
    EXPECT_LT(MaxBudgetError(SettlingModelKind::Model2, true, true), 1e-12);
}

// Homogeneous decay: with no shear, dk/dt = -eps, deps/dt = -C2 eps^2/k, so
// k = k0 (1 + t/T)^-n, n = 1/(C2 - 1), T = n k0 / eps0.
TEST(KEpsilon, HomogeneousDecayMatchesAnalytic) {
    SimulationSettings s = Blob(0.01, 0.2);
    s.turbulence.model = TurbulenceModelKind::KEpsilon;
    s.turbulence.kInitial = 1e-3;
    s.turbulence.epsInitial = 1e-4;
    Simulation sim(s);
    const Real tEnd = 2.0;
    while (sim.Time() < tEnd - 1e-12) ASSERT_EQ(sim.Step(tEnd - sim.Time()), StepOk);
    const TurbulenceSettings& t = s.turbulence;
    const Real n = 1 / (t.c2 - 1), T = n * t.kInitial / t.epsInitial;
    const Real kExact = t.kInitial * std::pow(1 + tEnd / T, -n);
    const Real eExact = n * t.kInitial / T * std::pow(1 + tEnd / T, -n - 1);
    const ParticleArrays& p = sim.Particles();
    Real kMin = 1e30, kMax = 0, eMin = 1e30, eMax = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        kMin = std::min(kMin, p.k[i]);
        kMax = std::max(kMax, p.k[i]);
        eMin = std::min(eMin, p.eps[i]);
        eMax = std::max(eMax, p.eps[i]);
    }
    std::printf(
        "k-epsilon decay at t = %.1f s: k in [%.5e, %.5e] (exact %.5e), eps in [%.5e, "
        "%.5e] (exact %.5e)\n",
        tEnd, kMin, kMax, kExact, eMin, eMax, eExact);
    EXPECT_NEAR(kMin, kExact, 0.01 * kExact);
    EXPECT_NEAR(kMax, kExact, 0.01 * kExact);
    EXPECT_NEAR(eMin, eExact, 0.01 * eExact);
    EXPECT_NEAR(eMax, eExact, 0.01 * eExact);
}

}  // namespace
}  // namespace nigori

namespace nigori {
namespace {

// The settling model is picked by name and can change between steps (a branch does this).
TEST(SettlingModels, SwitchBetweenSteps) {
    SimulationSettings s = testing::DamBreakClosed(10);
    s.fluidBlocks[0].concentration = 0.1;
    s.sediment.model = SettlingModelKind::Model2;
    Simulation sim(s);
    EXPECT_STREQ(sim.SettlingModelName(), "model_2");
    for (int k = 0; k < 50; ++k) ASSERT_EQ(sim.Step(), StepOk);
    const Real before = sim.SuspendedVolume() + sim.DepositedVolume();
    s.sediment.model = SettlingModelKind::Model1;
    sim.SetSettings(s);
    EXPECT_STREQ(sim.SettlingModelName(), "model_1");
    for (int k = 0; k < 50; ++k) ASSERT_EQ(sim.Step(), StepOk);
    const Real w = SettlingSpeed(s.sediment.d50, s.sediment.rhoS, s.fluid.rho0, s.fluid.nu, 9.81,
                                 DragLaw::Stokes);
    const ParticleArrays& p = sim.Particles();
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) == ParticleType::Fluid) {
            ASSERT_NEAR(p.us[i].y(), -w, 1e-15) << i;
        }
    }
    EXPECT_NEAR(sim.SuspendedVolume() + sim.DepositedVolume(), before, 1e-12 * before);
}

}  // namespace
}  // namespace nigori

namespace nigori {
namespace {

// B7 on a bed: with a prescribed Shields number and no settling, each bed particle gives
// A_b p_s dt of its deposit to the fluid (A_b = d0 per metre), and no more than it holds.
TEST(Pickup, B7PrescribedShieldsOnFlatBed) {
    SimulationSettings s = testing::Hydrostatic(0.01, 0.1, 0.3);
    s.sediment.model = SettlingModelKind::None;
    s.sediment.pickup.enabled = true;
    s.sediment.pickup.shields = ShieldsMethod::Fixed;
    s.sediment.pickup.shieldsFixed = 0.15;
    s.sediment.pickup.tauC = 0.067;
    Simulation sim(s);
    ParticleArrays& p = sim.Particles();
    const Real plenty = 1e-3, scarce = 1e-12;
    int beds = 0, scarceBeds = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        // Floor particles away from the corners (every one has fluid above it).
        if (p.Type(i) != ParticleType::Wall || p.normal[i].y() < 0.99) continue;
        if (p.x[i].x() < 0.03 || p.x[i].x() > 0.27) continue;
        const bool few = beds % 5 == 0;
        p.deposit[i] = few ? scarce : plenty;
        ++beds;
        scarceBeds += few;
    }
    ASSERT_GT(beds, 10);
    const Real before = sim.DepositedVolume();
    ASSERT_EQ(sim.Step(), StepOk);
    const Real dt = sim.LastDt();
    const Real ps = PickupFlux(0.15, 0.067, 0.00033, s.sediment.rhoS / s.fluid.rho0, 9.81,
                               s.sediment.d50, s.fluid.nu);
    const Real expected = (beds - scarceBeds) * 0.01 * ps * dt + scarceBeds * scarce;
    const Real gained = sim.SuspendedVolume();
    std::printf("pick-up: p_s = %.4e m/s, picked %.6e m^3/m in one step (expected %.6e)\n", ps,
                gained, expected);
    EXPECT_NEAR(gained, expected, 1e-3 * expected);
    EXPECT_NEAR(sim.DepositedVolume() + gained, before, 1e-12 * before);  // moved, not made
    for (std::size_t i = 0; i < p.Size(); ++i) EXPECT_GE(p.deposit[i], 0);
}

}  // namespace
}  // namespace nigori

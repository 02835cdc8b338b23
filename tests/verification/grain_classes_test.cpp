// Grain-size classes (issue 16): the bidisperse settling column against the kinematic (shock)
// solution, conservation per class, and one class given explicitly against the one-size run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "case/case_loader.h"
#include "core/sediment.h"
#include "core/simulation.h"
#include "tests/support/fit.h"
#include "tests/support/test_cases.h"

namespace nigori {
namespace {

/// Height of the highest level where the row-averaged c (the central half of the column)
/// crosses level downwards.
Real CrossingHeight(const ParticleArrays& p, const std::vector<Real>& c, Real d0, Real width,
                    Real level) {
    std::vector<Real> sum(200, 0), cnt(200, 0);
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        if (p.x[i].x() < 0.25 * width || p.x[i].x() > 0.75 * width) continue;
        const auto row = static_cast<std::size_t>(std::clamp(p.x[i].y() / d0, 0.0, 199.0));
        sum[row] += c[i];
        cnt[row] += 1;
    }
    for (std::size_t r = 199; r > 0; --r) {
        if (cnt[r - 1] == 0) continue;
        const Real below = sum[r - 1] / cnt[r - 1];
        const Real above = cnt[r] > 0 ? sum[r] / cnt[r] : 0;
        if (below >= level && above < level)
            return (static_cast<Real>(r) - 0.5 + (below - level) / (below - above)) * d0;
    }
    return 0;
}

/// The kinematic solution of a bidisperse column (fine f, coarse c) from the uniform state
/// (cf0, cc0): the velocity functions u_f(Cf, Cc), u_c(Cf, Cc) (m/s, downwards) give the
/// lower shock s2 = u_c(cf0, cc0) (mixture below, fines only above), the fines' concentration
/// cf1 above it from the fines' jump condition s2 (cf1 - cf0) = cf1 u_f(cf1, 0) - cf0
/// u_f(cf0, cc0), and the upper shock s1 = u_f(cf1, 0) (clear water above).
struct Shocks {
    Real s1 = 0, s2 = 0, cf1 = 0, fluxF = 0, fluxC = 0;  ///< m/s, 1, m/s (bed fluxes)
};
using Velocity = std::function<Real(Real, Real)>;
Shocks SolveShocks(const Velocity& uf, const Velocity& uc, Real cf0, Real cc0) {
    Shocks s;
    s.s2 = uc(cf0, cc0);
    const auto jump = [&](Real cf1) {
        return s.s2 * (cf1 - cf0) - (cf1 * uf(cf1, 0) - cf0 * uf(cf0, cc0));
    };
    // The root above cf0 (the fines are enriched where the coarse grains have left).
    Real lo = cf0, hi = std::min(Real(0.6), 4 * cf0 + 0.1);
    if (jump(lo) == 0)
        hi = lo;  // a linear flux (no hindrance): the fines keep cf0
    else
        EXPECT_LT(jump(lo) * jump(hi), 0) << "no fines concentration solves the jump condition";
    for (int it = 0; it < 200 && hi > lo; ++it) {
        const Real mid = 0.5 * (lo + hi);
        (jump(lo) * jump(mid) <= 0 ? hi : lo) = mid;
    }
    s.cf1 = 0.5 * (lo + hi);
    s.s1 = uf(s.cf1, 0);
    s.fluxF = cf0 * uf(cf0, cc0);
    s.fluxC = cc0 * uc(cf0, cc0);
    return s;
}

/// Masliyah-Lockett-Bassoon, written out here independently of core's HinderedFactors:
/// slip v_k = w_k (1 - C)^(n-2) (rho_s - rho_mix) / (rho_s - rho_l), u_k = v_k - sum C_j v_j.
struct Mlb {
    Real wf, wc, n, rhoS, rhoL;
    Real Slip(Real w, Real cf, Real cc) const {
        const Real c = cf + cc, rhoMix = rhoL + (rhoS - rhoL) * c;
        return w * std::pow(1 - c, n - 2) * (rhoS - rhoMix) / (rhoS - rhoL);
    }
    Real Uf(Real cf, Real cc) const {
        return Slip(wf, cf, cc) - cf * Slip(wf, cf, cc) - cc * Slip(wc, cf, cc);
    }
    Real Uc(Real cf, Real cc) const {
        return Slip(wc, cf, cc) - cf * Slip(wf, cf, cc) - cc * Slip(wc, cf, cc);
    }
};

struct ColumnRun {
    Shocks expected;
    Real s1 = 0, s2 = 0, fluxF = 0, fluxC = 0;  ///< measured, m/s
    Real maxClassError = 0;                     ///< largest relative per-class budget error
};

ColumnRun RunTwoClassColumn(const std::vector<std::string>& sets) {
    const Case c = LoadCaseFile(testing::CasePath("settling_column_two_classes.toml"), sets);
    const SimulationSettings& s = c.sim;
    const Real width = 0.05, h0 = 0.1, d0 = s.particles.spacing;
    const Real c0 = s.fluidBlocks[0].concentration;
    const Real cf0 = c0 * s.sediment.classes[0].fraction, cc0 = c0 * s.sediment.classes[1].fraction;
    const DragLaw law = EffectiveDrag(s.sediment, s.sediment.model);
    const Real g = s.fluid.gravity.norm();
    const Real wf =
        SettlingSpeed(s.sediment.classes[0].d, s.sediment.rhoS, s.fluid.rho0, s.fluid.nu, g, law);
    const Real wc =
        SettlingSpeed(s.sediment.classes[1].d, s.sediment.rhoS, s.fluid.rho0, s.fluid.nu, g, law);
    ColumnRun r;
    if (s.sediment.hinderedLaw == HinderedLaw::Mlb) {
        const Mlb m{wf, wc, s.sediment.hinderedExponent, s.sediment.rhoS, s.fluid.rho0};
        r.expected = SolveShocks([&](Real a, Real b) { return m.Uf(a, b); },
                                 [&](Real a, Real b) { return m.Uc(a, b); }, cf0, cc0);
    } else {
        const Real n = s.sediment.hinderedExponent;
        r.expected =
            SolveShocks([&](Real a, Real b) { return wf * std::pow(1 - a - b, n); },
                        [&](Real a, Real b) { return wc * std::pow(1 - a - b, n); }, cf0, cc0);
    }
    const Shocks& e = r.expected;
    Simulation sim(c.sim);
    const ParticleArrays& p = sim.Particles();
    const Real t2 = h0 / e.s2, t1 = h0 / e.s1;
    std::vector<Real> ts2, hs2, depF, depC, ts1, hs1;
    for (Real next = 0.1; next <= 0.6 * t1 + 1e-9; next += 0.1) {
        while (sim.Time() < next - 1e-12) {
            const StepStatus st = sim.Step(next - sim.Time());
            EXPECT_EQ(st, StepOk) << DescribeStepStatus(st);
            if (st != StepOk) return r;
        }
        const Diagnostics d = sim.Diagnose();
        for (std::size_t k = 0; k < 2; ++k) {
            const Real all = d.suspendedClass[k] + d.depositedClass[k];
            const Real v0 = c0 * s.sediment.classes[k].fraction * h0 * width;
            r.maxClassError = std::max(r.maxClassError, std::abs(all / v0 - 1));
        }
        const Real t = sim.Time();
        if (t >= 0.15 * t2 && t <= 0.6 * t2) {
            ts2.push_back(t);
            hs2.push_back(CrossingHeight(p, p.cClass[1], d0, width, 0.5 * cc0));
            depF.push_back(d.depositedClass[0] / width);
            depC.push_back(d.depositedClass[1] / width);
        }
        if (t >= 0.15 * t1) {
            ts1.push_back(t);
            hs1.push_back(CrossingHeight(p, p.cClass[0], d0, width, 0.5 * e.cf1));
        }
    }
    r.s1 = -testing::Slope(ts1, hs1);
    r.s2 = -testing::Slope(ts2, hs2);
    r.fluxF = testing::Slope(ts2, depF);
    r.fluxC = testing::Slope(ts2, depC);
    std::printf(
        "two-class column: upper shock %.4f mm/s (kinematic %.4f, %+.2f%%), lower %.4f mm/s "
        "(%.4f, %+.2f%%), fines in between %.4f (%.4f at the start); bed flux fine %.4e "
        "(%.4e, %+.2f%%), coarse %.4e (%.4e, %+.2f%%) m/s; max class budget error %.1e\n",
        1e3 * r.s1, 1e3 * e.s1, 100 * (r.s1 / e.s1 - 1), 1e3 * r.s2, 1e3 * e.s2,
        100 * (r.s2 / e.s2 - 1), e.cf1, cf0, r.fluxF, e.fluxF, 100 * (r.fluxF / e.fluxF - 1),
        r.fluxC, e.fluxC, 100 * (r.fluxC / e.fluxC - 1), r.maxClassError);
    return r;
}

void ExpectShocks(const ColumnRun& r) {
    EXPECT_NEAR(r.s1, r.expected.s1, 0.03 * r.expected.s1);
    EXPECT_NEAR(r.s2, r.expected.s2, 0.03 * r.expected.s2);
    EXPECT_NEAR(r.fluxF, r.expected.fluxF, 0.03 * r.expected.fluxF);
    EXPECT_NEAR(r.fluxC, r.expected.fluxC, 0.03 * r.expected.fluxC);
    EXPECT_LT(r.maxClassError, 1e-12);
}

// Model-2 with the default polydisperse hindrance (Masliyah-Lockett-Bassoon).
TEST(SettlingColumn, TwoClassesFollowTheKinematicShocksMlb) { ExpectShocks(RunTwoClassColumn({})); }

// The single-size Richardson-Zaki factor of the total C on each class.
TEST(SettlingColumn, TwoClassesFollowTheKinematicShocksRichardsonZaki) {
    ExpectShocks(RunTwoClassColumn({"sediment.hindered_law=richardson_zaki"}));
}

}  // namespace
}  // namespace nigori

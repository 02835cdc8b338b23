// The turbid lock release (cases/turbid_lock.toml: Model-2, k-epsilon, pick-up) at its spacing
// (1 cm) and at 5 mm, 5 s (about 3 min on 2 cores): issue 14's two-spacing check of a turbid
// current's front. The tank is 1.5 m long, so both currents reach its end wall (at about
// t = 4 s) and the run-out is the tank's; the front on the way there is what converges.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "case/case_loader.h"
#include "core/simulation.h"
#include "tests/support/fit.h"
#include "tests/support/step_to.h"

namespace nigori {
namespace {

struct LockRun {
    std::vector<Real> time, front;  ///< s; m, the current_front probe every 0.5 s
    Real runOut = 0;                ///< m, the furthest front
    bool ok = true;
};

LockRun RunTurbidLock(Real spacing, Real end) {
    const Case c = LoadCaseFile(testing::CasePath("turbid_lock.toml"),
                                {"particles.spacing=" + std::to_string(spacing)});
    Simulation sim(c.sim);
    LockRun r;
    for (int k = 1; k * Real(0.5) <= end + 1e-9; ++k) {
        if (!testing::StepTo(sim, k * Real(0.5))) {
            r.ok = false;
            return r;
        }
        Real x = NAN;
        for (const auto& [key, value] : sim.Diagnose().probes)
            if (key == "current_front_x") x = value;
        r.time.push_back(sim.Time());
        r.front.push_back(x);
        if (std::isfinite(x)) r.runOut = std::max(r.runOut, x);
    }
    return r;
}

TEST(TurbidLockSlow, FrontConvergesFromOneCentimetreToFiveMillimetres) {
    const LockRun coarse = RunTurbidLock(0.01, 5), fine = RunTurbidLock(0.005, 5);
    ASSERT_TRUE(coarse.ok);
    ASSERT_TRUE(fine.ok);
    ASSERT_EQ(coarse.front.size(), fine.front.size());
    // Measured 2026-12-24: 0.561 / 0.574 m at 1 s, 0.867 / 0.890 at 2 s, 1.184 / 1.217 at 3 s
    // (1 cm / 5 mm, 2.3-2.7 % apart); both at the end wall, 1.50 m, from 4.5 s.
    for (std::size_t k = 0; k < fine.front.size(); ++k) {
        const Real t = fine.time[k];
        std::printf("  t = %.1f s: front %.3f m (1 cm), %.3f m (5 mm)\n", t, coarse.front[k],
                    fine.front[k]);
        if (t < 0.9 || t > 3.6) continue;  // on the way: from the collapse to the end wall
        EXPECT_NEAR(coarse.front[k], fine.front[k], 0.05 * fine.front[k]) << "t = " << t << " s";
    }
    std::printf("  run-out %.3f m (1 cm), %.3f m (5 mm)\n", coarse.runOut, fine.runOut);
    EXPECT_NEAR(coarse.runOut, fine.runOut, 0.05 * fine.runOut);
    EXPECT_GT(fine.runOut, 1.45) << "the current should reach the end wall (1.5 m)";
}

}  // namespace
}  // namespace nigori

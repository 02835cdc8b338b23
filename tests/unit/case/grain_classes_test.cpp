// Grain-size classes (issue 16): the case keys and their errors, the log-normal classes, the
// polydisperse hindrance, one class against the one-size run, and pick-up from a mixed bed.
#include "core/sediment/grain_classes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "case/case_loader.h"
#include "core/sediment.h"
#include "core/simulation.h"
#include "tests/support/case_errors.h"
#include "tests/support/test_cases.h"

namespace nigori {
namespace {

/// A small turbid case; `sediment` is appended to its [sediment] table, `blocks` at the end.
std::string TurbidCase(const std::string& sediment, const std::string& blocks) {
    return "schema_version = 1\n[particles]\nspacing = 0.01\n[time]\nend = 0.1\n"
           "[sediment]\nmodel = \"model_2\"\n" +
           sediment +
           "\n[[fluid]]\nbox = [0.0, 0.0, 0.2, 0.1]\nconcentration = 0.05\n"
           "[[wall]]\npoints = [[0.0, 0.3], [0.0, 0.0], [0.3, 0.0], [0.3, 0.3]]\n" +
           blocks;
}

const std::string kTwo =
    "[[sediment.class]]\nname = \"fine\"\nd = 80e-6\nfraction = 0.3\n"
    "[[sediment.class]]\nname = \"coarse\"\nd = 150e-6\nfraction = 0.7\n";

std::string ErrorOf(const std::string& text, const std::vector<std::string>& sets = {}) {
    return testing::CaseErrorOf(text, "gsd.toml", sets);
}
using testing::Contains;

TEST(GrainClasses, ClassesLoadAndRoundTripThroughTheResolvedCase) {
    const Case c = LoadCaseString(TurbidCase("", kTwo), "gsd.toml");
    ASSERT_EQ(c.sim.sediment.classes.size(), 2u);
    EXPECT_EQ(c.sim.sediment.classes[1].name, "coarse");
    EXPECT_EQ(c.sim.sediment.classes[0].d, 80e-6);
    // d50 is the mass median: between the middles 0.15 (fine) and 0.65 (coarse).
    const Real t = (0.5 - 0.15) / (0.65 - 0.15);
    EXPECT_NEAR(c.sim.sediment.d50, std::exp(std::log(80e-6) + t * std::log(150.0 / 80.0)), 1e-15);
    const Case again = LoadCaseString(ResolvedToml(c), "resolved.toml");
    EXPECT_EQ(ResolvedToml(again), ResolvedToml(c));
    EXPECT_TRUE(DiffCases(c, again).empty());
    // A class key by --set, with the nested block's index.
    const Case set = LoadCaseString(TurbidCase("", kTwo), "gsd.toml", {"sediment.class.1.d=2e-4"});
    EXPECT_EQ(set.sim.sediment.classes[1].d, 2e-4);
}

TEST(GrainClasses, BadClassesAreRefusedNamingTheKey) {
    EXPECT_TRUE(
        Contains(ErrorOf(TurbidCase("",
                                    "[[sediment.class]]\nd = 1e-4\nfraction = 0.5\n"
                                    "[[sediment.class]]\nd = 2e-4\nfraction = 0.4\n")),
                 "sediment.class[0].fraction: the fractions of the 2 classes sum to 0.9, not 1"));
    EXPECT_TRUE(Contains(ErrorOf(TurbidCase("", "[[sediment.class]]\nd = 0\nfraction = 1\n")),
                         "sediment.class[0].d: 0.0 is out of range"));
    EXPECT_TRUE(Contains(ErrorOf(TurbidCase("", "[[sediment.class]]\nd = -1e-4\nfraction = 1\n")),
                         "sediment.class[0].d"));
    EXPECT_TRUE(Contains(
        ErrorOf(TurbidCase("",
                           "[[sediment.class]]\nname = \"a\"\nd = 1e-4\nfraction = 0.5\n"
                           "[[sediment.class]]\nname = \"a\"\nd = 2e-4\nfraction = 0.5\n")),
        "sediment.class[1].name: class name \"a\" is already used by sediment.class[0]"));
    EXPECT_TRUE(Contains(
        ErrorOf(TurbidCase("distribution = { kind = \"lognormal\", d50 = 110e-6 }\n", kTwo)),
        "sediment.distribution.kind: sediment.distribution and [[sediment.class]] blocks are "
        "both given"));
    EXPECT_TRUE(Contains(ErrorOf(TurbidCase("d50 = 1e-4\n", kTwo)),
                         "sediment.d50: is set by the grain-size classes"));
    EXPECT_TRUE(Contains(ErrorOf(TurbidCase("", "[[sediment.class]]\nfraction = 1\n")),
                         "sediment.class[0].d: missing (required)"));
    EXPECT_TRUE(Contains(ErrorOf(TurbidCase("",
                                            "[[sediment.class]]\nd = 1e-4\nfraction = 1\n"
                                            "size = 3\n")),
                         "sediment.class[0].size: unknown key"));
    EXPECT_TRUE(Contains(ErrorOf(TurbidCase("", kTwo), {"sediment.class.2.d=1e-4"}),
                         "block index 2 is out of range"));
    // The error names the file and line of the class.
    EXPECT_TRUE(Contains(
        ErrorOf(TurbidCase("", "[[sediment.class]]\nname = \"a b\"\nd = 1e-4\nfraction = 1\n")),
        "gsd.toml:"));
}

TEST(GrainClasses, LognormalDistributionMakesEqualMassClasses) {
    const Case c = LoadCaseString(
        TurbidCase("distribution = { kind = \"lognormal\", d50 = 110e-6, sigma_g = 1.3, "
                   "classes = 5 }\n",
                   ""),
        "gsd.toml");
    const auto& k = c.sim.sediment.classes;
    ASSERT_EQ(k.size(), 5u);
    EXPECT_EQ(k[0].name, "c1");
    EXPECT_NEAR(k[2].d, 110e-6, 1e-18);  // the middle class is the median
    // Symmetric in log d about d50, increasing, 1/5 of the mass each.
    EXPECT_NEAR(std::log(k[0].d / 110e-6), -std::log(k[4].d / 110e-6), 1e-12);
    for (std::size_t i = 0; i < 5; ++i) {
        EXPECT_NEAR(k[i].fraction, 0.2, 1e-15);
        if (i > 0) {
            EXPECT_GT(k[i].d, k[i - 1].d);
        }
    }
    // Phi(z) = 0.1 for the finest class: z = -1.2815515655.
    EXPECT_NEAR(k[0].d, 110e-6 * std::pow(1.3, -1.2815515655446004), 1e-15);
    // Its median is sediment.d50 unless given; both given must agree.
    const Case fromD50 = LoadCaseString(TurbidCase("d50 = 9e-5\n", ""), "gsd.toml",
                                        {"sediment.distribution.kind=lognormal"});
    EXPECT_NEAR(fromD50.sim.sediment.classes[2].d, 9e-5, 1e-18);
    EXPECT_TRUE(Contains(
        ErrorOf(TurbidCase("d50 = 9e-5\n", ""),
                {"sediment.distribution.kind=lognormal", "sediment.distribution.d50=1e-4"}),
        "sediment.distribution.d50: differs from sediment.d50"));
    // The resolved case lists the classes it made and reads back to the same case.
    const std::string resolved = ResolvedToml(c);
    EXPECT_TRUE(Contains(resolved, "# sediment.distribution made these 5 classes"));
    EXPECT_TRUE(Contains(resolved, "#   c1: d = "));
    EXPECT_EQ(ResolvedToml(LoadCaseString(resolved, "r.toml")), resolved);
}

TEST(GrainClasses, BranchRefusesOtherClassesAndAcceptsAnotherSettlingLaw) {
    const Case c = LoadCaseString(TurbidCase("", kTwo), "gsd.toml");
    const auto stateChanges = [&](const std::vector<std::string>& sets) {
        const Case b = LoadCaseString(ResolvedToml(c), "b.toml", sets);
        int n = 0;
        for (const KeyChange& k : DiffCases(c, b)) n += k.describesState;
        return n;
    };
    EXPECT_EQ(stateChanges({"sediment.class.0.d=9e-5"}), 1);
    EXPECT_EQ(stateChanges({"sediment.class.1.fraction=0.6", "sediment.class.0.fraction=0.4"}), 2);
    EXPECT_EQ(stateChanges({"sediment.class.1.name=big"}), 1);
    EXPECT_EQ(stateChanges({"sediment.model=model_1"}), 0);
    EXPECT_EQ(stateChanges({"sediment.hindered_law=richardson_zaki"}), 0);
}

TEST(GrainClasses, HinderanceOfOneClassIsRichardsonZaki) {
    const Real w0 = 0.01, n = 4.65;
    for (const Real c : {0.0, 0.05, 0.2, 0.5}) {
        const Real rho = 2650;
        Real h = 0;
        HinderedFactors(HinderedLaw::Mlb, n, 1000, &w0, &c, &rho, 1, &h);
        EXPECT_NEAR(h, std::pow(1 - c, n), 1e-14) << c;
        HinderedFactors(HinderedLaw::RichardsonZaki, n, 1000, &w0, &c, &rho, 1, &h);
        EXPECT_NEAR(h, std::pow(1 - c, n), 1e-14) << c;
    }
    // Two classes by hand (MLB): slips v_k = w_k (1 - C)^(n-2) (rho_s - rho_mix) / (rho_s - rho_l).
    const Real w[2] = {0.005, 0.02}, c[2] = {0.04, 0.06}, rho[2] = {3220, 3220};
    Real h[2];
    HinderedFactors(HinderedLaw::Mlb, n, 1000, w, c, rho, 2, h);
    const Real mix = 1000 + 2220 * 0.1, f = std::pow(0.9, n - 2) * (3220 - mix) / 2220;
    const Real v0 = w[0] * f, v1 = w[1] * f, back = c[0] * v0 + c[1] * v1;
    EXPECT_NEAR(h[0] * w[0], v0 - back, 1e-15);
    EXPECT_NEAR(h[1] * w[1], v1 - back, 1e-15);
    EXPECT_LT(h[0], h[1]);  // the fines feel the coarse grains' back-flow more
}

TEST(GrainClasses, MassMedianDiameter) {
    EXPECT_EQ(MassMedianDiameter({1e-4}, {2.0}), 1e-4);
    EXPECT_TRUE(std::isnan(MassMedianDiameter({1e-4, 2e-4}, {0, 0})));
    EXPECT_NEAR(MassMedianDiameter({2e-4, 1e-4}, {1, 1}), std::sqrt(2e-8), 1e-18);  // any order
    EXPECT_EQ(MassMedianDiameter({1e-4, 2e-4}, {1, 0}), 1e-4);
}

/// Runs text for `steps` steps and returns the state hash.
std::uint64_t HashAfter(const std::string& text, int steps) {
    const Case c = LoadCaseString(text, "one.toml");
    Simulation sim(c.sim);
    for (int i = 0; i < steps; ++i) EXPECT_EQ(sim.Step(), StepOk);
    return sim.StateHash();
}

// One class given explicitly is today's one-size run, bit for bit.
TEST(GrainClasses, OneExplicitClassEqualsTheOneSizeRun) {
    for (const std::string model : {"model_1", "model_2"}) {
        const std::string set = "model = \"" + model + "\"\n";
        const std::string oneSize =
            TurbidCase("d50 = 95e-6\nrho_s = 2650\npickup.enabled = true\n", "");
        const std::string oneClass = TurbidCase(
            "pickup.enabled = true\n",
            "[[sediment.class]]\nname = \"sand\"\nd = 95e-6\nfraction = 1\nrho_s = 2650\n");
        const std::uint64_t a = HashAfter(oneSize + "", 25), b = HashAfter(oneClass, 25);
        EXPECT_EQ(a, b) << model;
        EXPECT_NE(a, HashAfter(TurbidCase("d50 = 96e-6\nrho_s = 2650\npickup.enabled = true\n", ""),
                               25));  // and the hash does see the grain
    }
}

// Pick-up from a mixed bed: each class in proportion to its share of the bed and by its own
// Shields number (viscous bed shear: tau*_k = u*^2 / ((s - 1) g d_k)), at most what it holds.
TEST(GrainClasses, PickupFromAMixedBedFollowsTheFractionsAndTheShieldsNumbers) {
    SimulationSettings s = testing::Hydrostatic(0.01, 0.1, 0.3);
    s.sediment.model = SettlingModelKind::None;
    s.sediment.pickup.enabled = true;
    s.sediment.pickup.shields = ShieldsMethod::Viscous;
    s.sediment.pickup.tauC = 0.01;
    s.sediment.classes = {{"fine", 60e-6, 0.5, 0}, {"coarse", 200e-6, 0.5, 0}};
    Simulation sim(s);
    ParticleArrays& p = sim.Particles();
    ASSERT_EQ(p.Classes(), 2u);
    // A shear flow over the bed, a bed of 30 % fines (one particle with almost no coarse).
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) == ParticleType::Fluid) p.u[i] = Vec2(300.0 * p.x[i].y(), 0);
        if (p.Type(i) != ParticleType::Wall || p.normal[i].y() < 0.99) continue;
        if (p.x[i].x() < 0.03 || p.x[i].x() > 0.27) continue;
        p.depositClass[0][i] = 3e-4;
        p.depositClass[1][i] = p.x[i].x() < 0.05 ? 1e-13 : 7e-4;
    }
    p.SumClasses();
    const std::vector<std::vector<Real>> before = p.depositClass;
    ASSERT_EQ(sim.Step(), StepOk);
    const Real dt = sim.LastDt(), d0 = 0.01, sRatio = s.sediment.rhoS / s.fluid.rho0;
    // p.shields holds the last class's (coarse) Shields number; the fines' is d_c / d_f of it.
    Real expected[2] = {0, 0}, picked[2] = {0, 0};
    int beds = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Wall) continue;
        const Real all = before[0][i] + before[1][i];
        for (std::size_t k = 0; k < 2; ++k) {
            picked[k] += before[k][i] - p.depositClass[k][i];
            if (all <= 0) continue;
            const Real tau = p.shields[i] * s.sediment.classes[1].d / s.sediment.classes[k].d;
            const Real ps = PickupFlux(tau, 0.01, s.sediment.pickup.cp, sRatio, 9.81,
                                       s.sediment.classes[k].d, s.fluid.nu);
            expected[k] += std::min(before[k][i], d0 * ps * dt * before[k][i] / all);
        }
        beds += all > 0;
    }
    ASSERT_GT(beds, 10);
    std::printf(
        "mixed-bed pick-up in one step: fine %.6e (expected %.6e), coarse %.6e (%.6e) "
        "m^3/m\n",
        picked[0], expected[0], picked[1], expected[1]);
    ASSERT_GT(expected[1], 0);
    for (std::size_t k = 0; k < 2; ++k) {
        EXPECT_NEAR(picked[k], expected[k], 1e-9 * expected[k]) << k;
        // What the bed gave the fluid gained, per class: moved, not made.
        Real bed0 = 0;
        for (std::size_t i = 0; i < p.Size(); ++i)
            if (p.Type(i) == ParticleType::Wall) bed0 += before[k][i];
        EXPECT_NEAR(SuspendedClassVolume(p, k, d0) + DepositedClassVolume(p, k), bed0, 1e-12 * bed0)
            << k;
    }
    // The fines are picked up more than their 30 % share of the bed (smaller grains, larger
    // Shields number).
    EXPECT_GT(picked[0] / (picked[0] + picked[1]), 0.3);
    for (std::size_t i = 0; i < p.Size(); ++i)
        for (std::size_t k = 0; k < 2; ++k) EXPECT_GE(p.depositClass[k][i], 0);
}

}  // namespace
}  // namespace nigori

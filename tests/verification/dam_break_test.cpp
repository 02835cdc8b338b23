// Dam break, Koshizuka & Oka (1996) geometry (isph.md §15.3).
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "core/simulation.h"
#include "tests/support/test_cases.h"

namespace nigori {
namespace {

/// Linear interpolation in (T, Z/L) data.
Real Interp(const std::vector<std::pair<Real, Real>>& d, Real T) {
    for (std::size_t k = 1; k < d.size(); ++k)
        if (T <= d[k].first)
            return d[k - 1].second + (T - d[k - 1].first) / (d[k].first - d[k - 1].first) *
                                         (d[k].second - d[k - 1].second);
    return d.back().second;
}

// Experimental surge fronts (isph.md §15.3): Koshizuka & Oka (1996) and Martin & Moyce (1952,
// n^2 = 2, a = 2.25 in).
const std::vector<std::pair<Real, Real>> KoshizukaOka = {
    {0, 1.000},     {0.381, 1.111}, {0.769, 1.252}, {1.153, 1.505}, {1.537, 1.892},
    {1.935, 2.241}, {2.323, 2.615}, {2.719, 3.003}, {3.096, 3.624}};
const std::vector<std::pair<Real, Real>> MartinMoyce = {
    {0.0, 1.0},     {0.832, 1.217}, {1.219, 1.474}, {1.997, 2.292},
    {2.547, 2.995}, {3.345, 4.134}, {4.034, 4.944}};

constexpr Real L = 0.146;

TEST(DamBreak, SurgeFrontMatchesExperiments) {
    Simulation sim(testing::DamBreak(40, L));
    const Real ts = std::sqrt(2 * 9.81 / L);
    const int n0 = sim.NumFluid();
    // Step naturally (no dt cap, which would perturb the run) and interpolate the front
    // linearly between the two diagnostics that bracket each T.
    Real prevT = 0, prevZ = sim.Diagnose().probes[0].second / L;
    for (Real T : {1.5, 2.0, 2.5}) {
        Real curT = prevT, curZ = prevZ;
        while (curT < T) {
            prevT = curT;
            prevZ = curZ;
            ASSERT_EQ(sim.Step() & NonFinite, 0u);
            curT = sim.Time() * ts;
            curZ = sim.Diagnose().probes[0].second / L;
        }
        const Real z = prevZ + (T - prevT) / (curT - prevT) * (curZ - prevZ);
        prevT = curT;
        prevZ = curZ;
        // The two experiments differ by up to 5 %; the reference is their mean.
        const Real ko = Interp(KoshizukaOka, T), mm = Interp(MartinMoyce, T);
        const Real ref = 0.5 * (ko + mm);
        std::printf(
            "dam break T = %.2f: Z/L = %.3f, K&O %.3f (%+.1f%%), M&M %.3f (%+.1f%%), "
            "mean %+.1f%%\n",
            T, z, ko, 100 * (z - ko) / ko, mm, 100 * (z - mm) / mm, 100 * (z - ref) / ref);
        EXPECT_NEAR(z, ref, 0.10 * ref) << "T = " << T;
    }
    EXPECT_EQ(sim.NumFluid(), n0);
}

TEST(DamBreak, SameStateHashWithOneAndTwoThreads) {
    // Once with each preconditioner family: Jacobi (the default at this size) and the
    // multigrid V-cycle, whose setup runs in parallel too.
    for (Preconditioner pre : {Preconditioner::Auto, Preconditioner::Amg}) {
        auto run = [pre](int threads) {
            omp_set_num_threads(threads);
            SimulationSettings s = testing::DamBreak(20, L);
            s.pressure.preconditioner = pre;
            Simulation sim(s);
            for (int k = 0; k < 300; ++k) sim.Step();
            return sim.StateHash();
        };
        const auto one = run(1);
        const auto two = run(2);
        omp_set_num_threads(2);
        EXPECT_EQ(one, two);
    }
}

/// Carry the dam break through wall impact, plunging wave and sloshing to t = 2 s: no
/// particle leaves the tank, nothing becomes non-finite, particle count and volume conserved.
void RunToTwoSeconds(int columnsAcrossL) {
    Simulation sim(testing::DamBreakClosed(columnsAcrossL, L));
    const int nFluid = sim.NumFluid();
    const Real volume = sim.Diagnose().fluidVolume;
    const Real d0 = sim.Settings().particles.spacing;
    while (sim.Time() < 2.0) {
        const StepStatus st = sim.Step();
        ASSERT_EQ(st & (NonFinite | TimeStepTooSmall), 0u) << "t = " << sim.Time();
    }
    const Diagnostics d = sim.Diagnose();
    EXPECT_EQ(d.nFluid, nFluid);
    EXPECT_DOUBLE_EQ(d.fluidVolume, volume);
    const auto& p = sim.Particles();
    for (std::size_t i = 0; i < p.Size(); ++i) {
        ASSERT_TRUE(p.x[i].allFinite() && p.u[i].allFinite() && std::isfinite(p.p[i]));
        if (p.Type(i) != ParticleType::Fluid) continue;
        // Inside the tank: between the wall faces, above the floor (within a quarter spacing).
        EXPECT_GT(p.x[i].x(), -0.25 * d0);
        EXPECT_LT(p.x[i].x(), 4 * L + 0.25 * d0);
        EXPECT_GT(p.x[i].y(), -0.25 * d0);
    }
    std::printf("dam break to t = 2 s: %lld steps, %d fluid particles kept\n",
                static_cast<long long>(sim.StepCount()), d.nFluid);
}

TEST(DamBreak, CarriesOnToTwoSeconds) { RunToTwoSeconds(20); }

}  // namespace
}  // namespace nigori

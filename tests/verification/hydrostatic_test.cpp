// Hydrostatic tank (isph.md §15.2) and the stratified (two-density) variant.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "core/simulation.h"
#include "tests/support/layered_tank.h"
#include "tests/support/test_cases.h"

namespace nigori {
namespace {

struct Settled {
    Real meanBottom = 0;       ///< Pa, mean of p_bottom over the last third
    Real rmsFluctuation = 0;   ///< Pa
    Real maxSpeed = 0;         ///< m/s at the end
    Real maxDensityError = 0;  ///< at the end
    Real surfaceSpread = 0;    ///< m, max - min height of the top row at the end
};

/// Run to 10 sqrt(H/g) and measure (isph.md §15.2).
Settled RunToRest(Simulation& sim, Real H) {
    const Real tEnd = 10 * std::sqrt(H / 9.81);
    std::vector<Real> samples;
    Real next = 0;
    while (sim.Time() < tEnd) {
        const StepStatus st = sim.Step();
        EXPECT_EQ(st & NonFinite, 0u);
        if (sim.Time() >= next && sim.Time() > 2 * tEnd / 3) {
            samples.push_back(sim.Diagnose().probes[0].second);
            next = sim.Time() + 0.01;
        }
    }
    Settled r;
    for (Real s : samples) r.meanBottom += s / samples.size();
    for (Real s : samples)
        r.rmsFluctuation += (s - r.meanBottom) * (s - r.meanBottom) / samples.size();
    r.rmsFluctuation = std::sqrt(r.rmsFluctuation);
    const Diagnostics d = sim.Diagnose();
    r.maxDensityError = d.maxDensityError;
    const auto& p = sim.Particles();
    Real top = -1e9, topMin = 1e9;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        r.maxSpeed = std::max(r.maxSpeed, p.u[i].norm());
        top = std::max(top, p.x[i].y());
    }
    // The top row: fluid particles within half a spacing of the highest one.
    const Real d0 = sim.Settings().particles.spacing;
    for (std::size_t i = 0; i < p.Size(); ++i)
        if (p.Type(i) == ParticleType::Fluid && p.x[i].y() > top - 0.5 * d0)
            topMin = std::min(topMin, p.x[i].y());
    r.surfaceSpread = top - topMin;
    return r;
}

void ExpectAtRest(const Settled& r, Real rhoGH, Real H, Real d0) {
    EXPECT_NEAR(r.meanBottom, rhoGH, 0.02 * rhoGH);
    EXPECT_LT(r.rmsFluctuation, 0.05 * rhoGH);
    EXPECT_LT(r.maxSpeed, 0.01 * std::sqrt(9.81 * H));
    EXPECT_LT(r.maxDensityError, 0.01);
    EXPECT_LT(r.surfaceSpread, 0.5 * d0);
}

TEST(Hydrostatic, BottomPressureIsRhoGH) {
    const Real H = 0.5, d0 = 0.01;
    Simulation sim(testing::Hydrostatic(d0, H));
    const Settled r = RunToRest(sim, H);
    std::printf(
        "hydrostatic: p_bottom %.1f Pa (rho g H = 4905), rms %.2f Pa, max|u| %.2e m/s, "
        "max|eps| %.2e, surface spread %.2e m\n",
        r.meanBottom, r.rmsFluctuation, r.maxSpeed, r.maxDensityError, r.surfaceSpread);
    ExpectAtRest(r, 1000 * 9.81 * H, H, d0);
}

TEST(Hydrostatic, BottomPressureIsRhoGHWithoutEcs) {
    const Real H = 0.5, d0 = 0.01;
    SimulationSettings s = testing::Hydrostatic(d0, H);
    s.scheme.ecs = false;
    Simulation sim(s);
    const Settled r = RunToRest(sim, H);
    ExpectAtRest(r, 1000 * 9.81 * H, H, d0);
}

/// pressure.surface_pressure = half_spacing: the flagged top row holds rho g d0 / 2,
/// the hydrostatic pressure at its centres half a spacing below the column's top face, so the
/// pressure below is rho g (H - y) with H that face. With p = 0 on the top row the column's
/// pressure is that of a column half a spacing lower.
TEST(Hydrostatic, HalfSpacingSurfacePressureIsTheTopFacesHydrostatic) {
    const Real H = 0.5, d0 = 0.01;
    const Real rhoGH = 1000 * 9.81 * H;
    SimulationSettings s = testing::Hydrostatic(d0, H);
    s.pressure.surfacePressure = PressureSettings::SurfacePressure::Zero;
    Simulation zero(s);
    const Settled z = RunToRest(zero, H);
    s.pressure.surfacePressure = PressureSettings::SurfacePressure::HalfSpacing;
    Simulation half(s);
    const Settled h = RunToRest(half, H);
    std::printf(
        "hydrostatic p_bottom: surface p = 0 %.1f Pa, half_spacing %.1f Pa (rho g H = %.1f)\n",
        z.meanBottom, h.meanBottom, rhoGH);
    ExpectAtRest(h, rhoGH, H, d0);
    // The top row's own value shifts the column by rho g d0 / 2 (1 % of rho g H here).
    EXPECT_NEAR(h.meanBottom - z.meanBottom, 1000 * 9.81 * d0 / 2, 0.2 * 1000 * 9.81 * d0 / 2);
    EXPECT_LT(std::abs(h.meanBottom - rhoGH), std::abs(z.meanBottom - rhoGH));
}

/// Fluid filling a box closed by a lid has no free surface: the PPE holds its highest particle
/// at p = 0 (Projection::NumberRows) and the water stays at rest with the hydrostatic pressure
/// below it. Without that the matrix is singular and the first step blows the fluid out of the
/// box.
TEST(Hydrostatic, ClosedBoxWithoutFreeSurfaceStaysAtRest) {
    const Real H = 0.2, W = 0.2, d0 = 0.01;
    SimulationSettings s = testing::Hydrostatic(d0, H, W);
    s.walls[0].points = {Vec2(0, H), Vec2(0, 0), Vec2(W, 0), Vec2(W, H), Vec2(0, H)};
    // The step the test was made with (the old default). The one pinned particle is noisier
    // than a free surface at larger steps: at the gravity rule's 2.87 ms the density error
    // reaches 3.2 %, at 2.5 ms 1.3 %, at 2 ms max|u| 4.4e-4 m/s (docs/research/b8-lock-exchange).
    s.time.maxDt = 1e-3;
    Simulation sim(s);
    const int fluid = sim.NumFluid();
    const Settled r = RunToRest(sim, H);
    // p = 0 at the pinned particle, the top row's centre d0/2 below the lid.
    const Real rhoGH = 1000 * 9.81 * (H - d0 / 2);
    std::printf(
        "closed box: p_bottom %.1f Pa (rho g (H - d0/2) = %.1f), rms %.2f Pa, max|u| "
        "%.2e m/s\n",
        r.meanBottom, rhoGH, r.rmsFluctuation, r.maxSpeed);
    EXPECT_EQ(sim.NumFluid(), fluid);
    int surface = 0;
    for (std::size_t i = 0; i < sim.Particles().Size(); ++i)
        if (sim.Particles().Type(i) == ParticleType::Fluid && sim.Particles().surface[i]) ++surface;
    EXPECT_EQ(surface, 0);
    ExpectAtRest(r, rhoGH, H, d0);
}

/// Fluid particles flagged as free surface after one step.
int SurfaceCount(const SimulationSettings& s) {
    Simulation sim(s);
    EXPECT_EQ(sim.Step(), StepOk);
    int count = 0;
    const auto& p = sim.Particles();
    for (std::size_t i = 0; i < p.Size(); ++i)
        if (p.Type(i) == ParticleType::Fluid && p.surface[i]) ++count;
    return count;
}

// The automatic free-surface threshold (free_surface.beta = 0) keeps 0.97 for the default
// kernel and drops below the second row of a flat surface for wide kernels (n/n0 of that row
// is 0.927 at h = 2 d0), so exactly the top row of a tank at rest is Dirichlet.
TEST(Hydrostatic, AutomaticBetaFlagsOnlyTheTopRow) {
    const Real d0 = 0.01, H = 0.2, W = 0.3;
    const int row = static_cast<int>(std::lround(W / d0));
    SimulationSettings s = testing::Hydrostatic(d0, H, W);
    EXPECT_EQ(Simulation(s).Settings().freeSurface.beta, 0.97);
    EXPECT_EQ(SurfaceCount(s), row);
    {
        Simulation sim(s);
        sim.SetSettings(s);  // a branch's settings: beta = 0 is resolved again
        EXPECT_EQ(sim.Settings().freeSurface.beta, 0.97);
    }
    s.particles.smoothingRatio = 2.0;
    const Real beta = Simulation(s).Settings().freeSurface.beta;
    EXPECT_NEAR(beta, 0.9274 - 0.025, 1e-3);
    EXPECT_EQ(SurfaceCount(s), row);
    // The fixed threshold flags the second row too, by n* alone (MPS); asymmetric detection
    // flags 58 of the two rows' 60 (its moment test passes two second-row particles).
    s.freeSurface.beta = 0.97;
    s.freeSurface.detection = SurfaceDetection::NumberDensity;
    EXPECT_GE(SurfaceCount(s), 2 * row);
}

/// Issue 14: the layered tank at rest for one buoyancy period 2 pi sqrt(H / g') = 14.2 s
/// (H = 0.5 m, g' = 0.0976 m/s^2). With scheme.pair_density = "path" every pair sees the
/// density of the fluid between its particles, so the hydrostatic pressure balances gravity
/// pair by pair: max|u| stays below 0.01 sqrt(g' H) = 2.2 mm/s and does not grow (measured
/// 3e-5 ... 9e-5 m/s, as a tank of one density). The mean (rho_i + rho_j) / 2 misweights the
/// pairs that span two rows, and the side walls start a motion that passes the bound near 6 s
/// (3.3 mm/s) and keeps growing (1.1 cm/s at 12 s).
TEST(Hydrostatic, SharpOnePercentLayerStaysAtRest) {
    const Real gPrime = testing::LayeredTankReducedGravity(1010), H = 0.5;
    const Real period = 2 * 3.14159265358979 * std::sqrt(H / gPrime);
    const Real bound = 0.01 * std::sqrt(gPrime * H);
    const std::vector<Real> speeds = testing::LayeredTankSpeeds(1010, period);
    ASSERT_GE(speeds.size(), 4u);
    for (std::size_t k = 0; k < speeds.size(); ++k)
        EXPECT_LT(speeds[k], bound) << "t = " << 0.5 * (k + 1) << " s";
    const testing::HalvesMax h = testing::MaxOverHalves(speeds);
    std::printf(
        "sharp 1 %% layer: max|u| %.2e m/s over the first half period, %.2e over the "
        "second (bound %.2e)\n",
        h.first, h.second, bound);
    EXPECT_LE(h.second, h.first);
}

/// The same tank with a 30 % jump for three buoyancy periods (8.3 s). Without the interface
/// viscosity (scheme.interface_viscosity = 0) a motion that starts where the jump meets the side
/// walls grows (measured: max|u| 7.1e-4 m/s over the first half, 7.5e-4 over the second, 4.5e-3
/// by 14 s); with it (the default) 1.2e-4 and 8.7e-5 m/s. Both are asserted, and that the damped
/// second half is at least four times below the undamped one, so that the check is seen to fail
/// without the damping. (The tank periodic along x, without side walls, rests without
/// it since the path density's corner ties were fixed; before, it grew by e every 2 s:
/// Projection.PathDensityAcrossALatticeJumpIsTheMeanAndMirrorSymmetric.)
TEST(Hydrostatic, SharpThirtyPercentJumpIsDampedByTheInterfaceViscosity) {
    const Real gPrime = testing::LayeredTankReducedGravity(1300), H = 0.5;
    const Real period = 2 * 3.14159265358979 * std::sqrt(H / gPrime);
    const Real bound = 0.01 * std::sqrt(gPrime * H);
    testing::LayeredTankOptions o;
    const std::vector<Real> damped = testing::LayeredTankSpeeds(1300, 3 * period, o);
    o.interfaceViscosity = 0;
    const std::vector<Real> undamped = testing::LayeredTankSpeeds(1300, 3 * period, o);
    ASSERT_GE(damped.size(), 8u);
    ASSERT_EQ(undamped.size(), damped.size());
    for (std::size_t k = 0; k < damped.size(); ++k)
        EXPECT_LT(damped[k], bound) << "t = " << 0.5 * (k + 1) << " s";
    const testing::HalvesMax h = testing::MaxOverHalves(damped);
    const testing::HalvesMax off = testing::MaxOverHalves(undamped);
    std::printf(
        "sharp 30 %% layer, three periods: max|u| %.2e m/s over the first half, %.2e over the "
        "second (bound %.2e); without the interface viscosity %.2e and %.2e\n",
        h.first, h.second, bound, off.first, off.second);
    EXPECT_LE(h.second, h.first);
    EXPECT_GT(off.second, off.first);
    EXPECT_GT(off.second, 4 * h.second);
}

/// m_i da_i / dx_j of a pair of particles of the layered tank (heavy 0.25 m under light water),
/// by finite differences over one step of 1e-4 s from the lattice: the fluid particle nearest
/// (xi, yi) is read, the one nearest (xj, yj) moved by 1e-6 m along x and along y.
Mat2 Coupling(Real rhoHeavy, const Vec2& at, const Vec2& from) {
    const Real e = 1e-6, dt = 1e-4;
    const auto acceleration = [&](int dir, Real* mass) {
        SimulationSettings s = testing::Hydrostatic(0.01, 0.5);
        s.fluidBlocks = {{"heavy", Vec2(0, 0), Vec2(0.5, 0.25), rhoHeavy},
                         {"light", Vec2(0, 0.25), Vec2(0.5, 0.5), 1000.0}};
        s.time.maxDt = dt;
        Simulation sim(s);
        auto& p = sim.Particles();
        const auto nearest = [&](const Vec2& x) {
            std::size_t k = 0;
            Real best = 1e9;
            for (std::size_t i = 0; i < p.Size(); ++i)
                if (p.Type(i) == ParticleType::Fluid && (p.x[i] - x).norm() < best)
                    best = (p.x[i] - x).norm(), k = i;
            return k;
        };
        const std::int32_t id = p.id[nearest(at)];
        if (dir >= 0) p.x[nearest(from)][dir] += e;
        sim.Step();
        const auto& q = sim.Particles();
        for (std::size_t k = 0; k < q.Size(); ++k)
            if (q.id[k] == id) {
                if (mass) *mass = q.rho[k] * 0.01 * 0.01;
                return Vec2(q.u[k] / sim.Time());
            }
        ADD_FAILURE() << "particle lost";
        return Vec2(Vec2::Zero());
    };
    Real m = 0;
    const Vec2 base = acceleration(-1, &m);
    Mat2 k;
    for (int b = 0; b < 2; ++b) k.col(b) = m * (acceleration(b, nullptr) - base) / e;
    return k;
}

/// The antisymmetric part of a pair's coupling, |K_ij - K_ji^T| / |K_ij + K_ji^T|: zero where
/// the forces derive from an energy.
Real Asymmetry(Real rhoHeavy, const Vec2& xi, const Vec2& xj) {
    const Mat2 kij = Coupling(rhoHeavy, xi, xj), kji = Coupling(rhoHeavy, xj, xi);
    return (kij - kji.transpose()).norm() / (kij + kji.transpose()).norm();
}

/// In water of one density the projection's forces nearly derive from an energy: a pair's
/// couplings are symmetric to 0.05 % (a vertical and a diagonal pair, on either side of the
/// jump; the symmetric part is mostly the density relaxation's, the antisymmetric part 2e5
/// N/m^2). Across the jump they are not (printed; 12.3 % for the vertical pair of a 30 % jump
/// since the path density's corner ties were fixed, 36.7 % before, 1.3 % at 1 %): the pair
/// density's factor
/// rho_i / rho_ij, which balances the hydrostatic pressure there, has no counterpart in the
/// PPE's source, and the interface rows' oscillation grows (TwoLayerTankSlow;
/// docs/research/b8-lock-exchange, ninth stop).
TEST(Hydrostatic, PairCouplingsAreSymmetricInWaterOfOneDensity) {
    const Vec2 light(0.255, 0.355), lightAbove(0.255, 0.365), lightDiagonal(0.265, 0.365);
    const Vec2 heavy(0.255, 0.145), heavyDiagonal(0.265, 0.155);
    const Real a = Asymmetry(1300, light, lightAbove), b = Asymmetry(1300, light, lightDiagonal);
    const Real c = Asymmetry(1300, heavy, heavyDiagonal);
    const Real across = Asymmetry(1300, Vec2(0.255, 0.245), Vec2(0.255, 0.255));
    std::printf(
        "couplings' antisymmetric part: light pairs %.3f %% / %.3f %%, heavy pair %.3f %%; "
        "across the 30 %% jump %.1f %%\n",
        100 * a, 100 * b, 100 * c, 100 * across);
    EXPECT_LT(a, 0.005);
    EXPECT_LT(b, 0.005);
    EXPECT_LT(c, 0.005);
}

TEST(Hydrostatic, StratifiedPressureFollowsLayeredRhoGH) {
    // Heavy layer (1300 kg/m^3) under light water (1000 kg/m^3), each 0.25 m.
    const Real d0 = 0.01, H = 0.5;
    SimulationSettings s = testing::Hydrostatic(d0, H);
    s.fluidBlocks = {{"heavy", Vec2(0, 0), Vec2(0.5, 0.25), 1300.0},
                     {"light", Vec2(0, 0.25), Vec2(0.5, 0.5), 1000.0}};
    s.probes = {{ProbeKind::Pressure, "p_bottom", Vec2(0.25, 0.0), 0},
                {ProbeKind::Pressure, "p_interface", Vec2(0.25, 0.25), 0},
                {ProbeKind::Pressure, "p_mid_heavy", Vec2(0.25, 0.125), 0},
                {ProbeKind::Pressure, "p_mid_light", Vec2(0.25, 0.375), 0}};
    Simulation sim(s);
    const Settled r = RunToRest(sim, H);
    const Diagnostics d = sim.Diagnose();
    const Real g = 9.81;
    const Real expect[] = {g * (1300 * 0.25 + 1000 * 0.25), g * 1000 * 0.25,
                           g * (1300 * 0.125 + 1000 * 0.25), g * 1000 * 0.125};
    // Dirichlet p = 0 sits on the top-row centres, d0/2 below the surface, so every probe
    // reads rho g d0/2 low: a relative error d0 / (2 depth). Assert within 2 % where the depth
    // is at least H/2 (bottom, interface, middle of the heavy layer); print the shallow one.
    for (int k = 0; k < 4; ++k) {
        std::printf("stratified: %s %.1f Pa, expected %.1f Pa (%+.2f%%)\n",
                    d.probes[k].first.c_str(), d.probes[k].second, expect[k],
                    100 * (d.probes[k].second - expect[k]) / expect[k]);
        if (k < 3) {
            EXPECT_NEAR(d.probes[k].second, expect[k], 0.02 * expect[k]) << d.probes[k].first;
        }
    }
    EXPECT_NEAR(r.meanBottom, expect[0], 0.02 * expect[0]);
    EXPECT_LT(r.maxSpeed, 0.01 * std::sqrt(g * H));
}

}  // namespace
}  // namespace nigori

// Sediment formulas and operators (turbidity.md §5: B1, B3, B5, B7).
#include "core/sediment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/neighbour_grid.h"
#include "core/turbulence.h"

namespace nigori {
namespace {

constexpr Real kD50 = 110e-6, kRhoS = 3220, kRhoL = 1000, kNu = 1e-6, kG = 9.81;

// B1: the McLeod grain (SiC, 110 um) in water at rest.
TEST(Settling, B1SingleGrainSpeeds) {
    EXPECT_NEAR(SettlingSpeed(kD50, kRhoS, kRhoL, kNu, kG, DragLaw::Stokes), 14.64e-3,
                1e-3 * 14.64e-3);
    EXPECT_NEAR(SettlingSpeed(kD50, kRhoS, kRhoL, kNu, kG, DragLaw::SchillerNaumann), 12.35e-3,
                1e-3 * 12.35e-3);
    EXPECT_NEAR(SettlingSpeed(kD50, kRhoS, kRhoL, kNu, kG, DragLaw::Linear), 12.19e-3,
                1e-3 * 12.19e-3);
    // The drag law really is satisfied: w f(Re_p) = w_Stokes.
    const Real st = SettlingSpeed(kD50, kRhoS, kRhoL, kNu, kG, DragLaw::Stokes);
    const Real sn = SettlingSpeed(kD50, kRhoS, kRhoL, kNu, kG, DragLaw::SchillerNaumann);
    EXPECT_NEAR(sn * (1 + 0.15 * std::pow(sn * kD50 / kNu, 0.687)), st, 1e-12);
    const Real lin = SettlingSpeed(kD50, kRhoS, kRhoL, kNu, kG, DragLaw::Linear);
    EXPECT_NEAR(lin * (1 + 0.15 * lin * kD50 / kNu), st, 1e-12);
}

/// One fluid particle at rest with a given filtered acceleration.
Vec2 Model2Velocity(const Vec2& accel, DragLaw law, Real c = 0) {
    SimulationSettings s;
    s.sediment.model = SettlingModelKind::Model2;
    s.sediment.drag = law;
    ParticleArrays p;
    p.Add(Vec2(0, 0), ParticleType::Fluid, 1000, 0);
    p.accel[0] = accel;
    p.c[0] = c;
    WendlandKernel k(0.012);
    NeighbourGrid grid;
    const StageContext ctx{s, k, grid, 0.01, 1};
    std::vector<Vec2> us0;
    MakeSettlingModel(SettlingModelKind::Model2)->Velocities(ctx, p, us0);
    return p.us[0];
}

// B3: u_s0 follows g - Du/Dt (spec values with Schiller-Naumann drag; the paper's linear law
// checked against its closed form).
TEST(Settling, B3Model2FollowsFluidAcceleration) {
    const Vec2 g(0, -kG);
    const Vec2 rest = Model2Velocity(Vec2::Zero(), DragLaw::SchillerNaumann);
    EXPECT_NEAR(rest.y(), -12.35e-3, 0.01 * 12.35e-3);
    EXPECT_NEAR(rest.x(), 0, 1e-15);
    const Vec2 up = Model2Velocity(-0.5 * g, DragLaw::SchillerNaumann);  // accelerating up
    EXPECT_NEAR(up.y(), -17.75e-3, 0.01 * 17.75e-3);
    const Vec2 down = Model2Velocity(0.5 * g, DragLaw::SchillerNaumann);
    EXPECT_NEAR(down.y(), -6.54e-3, 0.01 * 6.54e-3);
    // Sideways acceleration tilts u_s against it: u_s0 is parallel to g - a.
    const Vec2 side = Model2Velocity(Vec2(0.3 * kG, 0), DragLaw::Linear);
    const Vec2 drive = g - Vec2(0.3 * kG, 0);
    EXPECT_NEAR(side.x() * drive.y() - side.y() * drive.x(), 0, 1e-15);
    EXPECT_NEAR(side.norm(), SettlingSpeed(kD50, kRhoS, kRhoL, kNu, drive.norm(), DragLaw::Linear),
                1e-15);
    // The linear law (paper eq. 4): closed-form values.
    EXPECT_NEAR(Model2Velocity(-0.5 * g, DragLaw::Linear).y(), -17.122e-3, 0.001 * 17.122e-3);
    EXPECT_NEAR(Model2Velocity(0.5 * g, DragLaw::Linear).y(), -6.601e-3, 0.001 * 6.601e-3);
    // Hindered settling (eq. 5): (1 - C)^4.65 = 0.509 at C0 = 0.1351.
    const Vec2 hind = Model2Velocity(Vec2::Zero(), DragLaw::SchillerNaumann, 0.1351);
    EXPECT_NEAR(hind.y() / rest.y(), std::pow(1 - 0.1351, 4.65), 1e-14);
    EXPECT_NEAR(hind.y(), -6.29e-3, 0.01 * 6.29e-3);
}

// B7: the pick-up function against van Rijn's form E / rho_s = 0.00033 sqrt((s-1) g d)
// D*^0.3 T^1.5, D* = d ((s-1) g / nu^2)^(1/3), which expands to Nielsen's form exactly. (The
// spec's example value 3.08e-5 m/s for tau* = 0.15, tau*c = 0.067 is 1.3 % low; both forms
// give 3.1185e-5 m/s.)
TEST(Pickup, B7NielsenVanRijnFlux) {
    const Real s = kRhoS / kRhoL;
    for (const Real tau : {0.08, 0.10, 0.15, 0.20, 0.30}) {
        const Real t = (tau - 0.067) / 0.067;
        const Real dstar = kD50 * std::cbrt((s - 1) * kG / (kNu * kNu));
        const Real vanRijn =
            0.00033 * std::sqrt((s - 1) * kG * kD50) * std::pow(dstar, 0.3) * std::pow(t, 1.5);
        EXPECT_NEAR(PickupFlux(tau, 0.067, 0.00033, s, kG, kD50, kNu), vanRijn, 1e-3 * vanRijn)
            << tau;
    }
    EXPECT_NEAR(PickupFlux(0.15, 0.067, 0.00033, s, kG, kD50, kNu), 3.1185e-5, 1e-3 * 3.1185e-5);
    EXPECT_EQ(PickupFlux(0.05, 0.067, 0.00033, s, kG, kD50, kNu), 0);
    // Prefactor of the spec (turbidity.md §2.3): 2.26e-5 m/s at T = 1.
    EXPECT_NEAR(PickupFlux(2 * 0.05, 0.05, 0.00033, s, kG, kD50, kNu), 2.26e-5, 0.005 * 2.26e-5);
}

TEST(Pickup, ShieldsNumberMethods) {
    SedimentSettings sed;
    const Real s = kRhoS / kRhoL;
    // Viscous sublayer: u*^2 = nu u_t / y.
    sed.pickup.shields = ShieldsMethod::Viscous;
    EXPECT_NEAR(ShieldsNumber(sed, 0.01, 1e-3, s, kG, kNu), kNu * 10 / ((s - 1) * kG * kD50),
                1e-12);
    // Smooth log law: the returned u* satisfies u_t / u* = ln(E y u* / nu) / kappa.
    sed.pickup.shields = ShieldsMethod::LogSmooth;
    const Real ut = 0.3, y = 2e-3;
    const Real tau = ShieldsNumber(sed, ut, y, s, kG, kNu);
    const Real us = std::sqrt(tau * (s - 1) * kG * kD50);
    EXPECT_NEAR(ut / us, std::log(sed.pickup.logE * y * us / kNu) / sed.pickup.kappa, 1e-9);
    sed.pickup.shields = ShieldsMethod::Fixed;
    sed.pickup.shieldsFixed = 0.123;
    EXPECT_EQ(ShieldsNumber(sed, ut, y, s, kG, kNu), 0.123);
}

TEST(Turbulence, FrictionVelocityLogLaw) {
    const Real ut = 0.5, y = 5e-3, nu = 1e-6;
    const Real u = FrictionVelocity(ut, y, nu, 0.41, 9.8);
    EXPECT_GT(y * u / nu, 11);
    EXPECT_NEAR(ut / u, std::log(9.8 * y * u / nu) / 0.41, 1e-9);
    // Slow flow: viscous sublayer.
    EXPECT_NEAR(FrictionVelocity(1e-3, 1e-3, nu, 0.41, 9.8), std::sqrt(nu * 1e-3 / 1e-3), 1e-15);
}

/// A square lattice of fluid particles (spacing d0, 2m+1 per side), optionally jittered, with
/// C = c0 + a . x; returns dC/dt at the centre particle from one sediment stage.
Real CentreRate(SettlingModelKind model, const Vec2& gravity, const Vec2& a, Real c0,
                bool normalise, Real jitter) {
    const Real d0 = 0.01;
    const int m = 8;
    SimulationSettings s;
    s.particles.spacing = d0;
    s.fluid.gravity = gravity;
    s.sediment.model = model;
    s.sediment.drag = DragLaw::Stokes;
    s.sediment.latticeNormalisation = normalise;
    s.sediment.accelShepard = false;
    ParticleArrays p;
    std::mt19937 rng(7);
    std::uniform_real_distribution<Real> u(-jitter, jitter);
    std::size_t centre = 0;
    for (int j = -m; j <= m; ++j) {
        for (int i = -m; i <= m; ++i) {
            if (i == 0 && j == 0) centre = p.Size();
            const Vec2 x =
                (i == 0 && j == 0) ? Vec2(0, 0) : Vec2(d0 * (i + u(rng)), d0 * (j + u(rng)));
            p.Add(x, ParticleType::Fluid, 1000, 0);
            p.c.back() = c0 + a.dot(x);
        }
    }
    WendlandKernel k(1.2 * d0);
    NeighbourGrid grid;
    std::vector<std::uint8_t> all(p.Size(), 1);
    grid.Bin(p.x, all, Vec2(-1, -1), Vec2(1, 1), k.Support());
    grid.BuildLists(p.x, all, k.Support());
    const StageContext ctx{s, k, grid, d0, 1};
    SedimentWork w;
    w.owner.assign(p.Size(), -1);
    const std::vector<Vec2> uOld(p.Size(), Vec2::Zero());
    const Real before = p.c[centre], dt = 1e-6;
    AdvanceSediment(ctx, *MakeSettlingModel(model), ComputeLatticeFactors(k, d0), uOld, dt, p, w);
    return (p.c[centre] - before) / dt;
}

// B5: the factor-2 upwind operator is consistent with -div(u_s C): C = a z, u_s = (0, -w)
// gives dC/dt = +w a in the interior.
TEST(SettlingOperator, B5UpwindConsistency) {
    const Vec2 g(0, -kG);
    const Real w = SettlingSpeed(kD50, kRhoS, kRhoL, kNu, kG, DragLaw::Stokes);
    const Real a = 0.7;
    // The raw SPH operator on the h = 1.2 d0 lattice is 3.6 % low (the SPH factor 0.964);
    // without the factor 2 it would be 50 % low.
    const Real raw = CentreRate(SettlingModelKind::Model1, g, Vec2(0, a), 0.5, false, 0);
    EXPECT_NEAR(raw / (w * a), 0.9638, 1e-3);
    // Lattice normalisation (default): within 2 %, on the lattice and on a jittered one. On
    // a jittered set the operator also moves uniform C between neighbours (sum_j V grad W
    // != 0, the zeroth-order SPH error, conservative); the response to the gradient is the
    // rate minus that of the uniform field (the operator is linear in C for Model-1).
    EXPECT_NEAR(CentreRate(SettlingModelKind::Model1, g, Vec2(0, a), 0.5, true, 0) / (w * a), 1,
                1e-7);  // exact up to the round-off of the finite difference in time
    for (const Real jitter : {0.0, 0.05, 0.1}) {
        const Real r1 = CentreRate(SettlingModelKind::Model1, g, Vec2(0, a), 0.5, true, jitter) -
                        CentreRate(SettlingModelKind::Model1, g, Vec2(0, 0), 0.5, true, jitter);
        EXPECT_NEAR(r1 / (w * a), 1, 0.02) << "model_1, jitter " << jitter;
        // Model-2 at small C (hindering negligible: (1 - C)^4.65 ~ 1 - 5e-5).
        const Real a2 = 1e-3, c2 = 1e-5;
        const Real r2 = CentreRate(SettlingModelKind::Model2, g, Vec2(0, a2), c2, true, jitter);
        EXPECT_NEAR(r2 / (w * a2), 1, 0.02) << "model_2, jitter " << jitter;
    }
    // A slanted settling direction and gradient: dC/dt = -u_s . grad C.
    const Vec2 gs(-kG * std::sin(0.5), -kG * std::cos(0.5));
    const Vec2 grad(0.3, 0.6);
    const Vec2 us = w * gs / kG;
    const Real exact = -us.dot(grad);
    EXPECT_NEAR(CentreRate(SettlingModelKind::Model1, gs, grad, 0.5, true, 0) / exact, 1, 0.02);
    EXPECT_NEAR(
        CentreRate(SettlingModelKind::Model2, gs, 1e-3 * grad, 1e-5, true, 0) / (1e-3 * exact), 1,
        0.02);
}

}  // namespace
}  // namespace nigori

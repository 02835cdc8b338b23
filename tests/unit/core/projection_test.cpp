// The projection stage alone (isph.md §14 steps 3-9) on a still water column.
#include "core/projection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <utility>
#include <vector>

#include "core/energy_budget.h"
#include "core/neighbours.h"
#include "tests/support/stage_setup.h"
#include "tests/support/test_cases.h"

namespace nigori {
namespace {

constexpr Real kH = 0.2, kD0 = 0.01, kG = 9.81, kRho = 1000;

/// The setup's lists for a step of dt, then the level-n measures and Predict.
StageContext PredictOn(testing::StageSetup& setup, Projection& proj, Real dt) {
    setup.Rebuild(NeighbourSkin(setup.settings, kD0, dt));
    const StageContext ctx = setup.Context();
    proj.MeasureLevelN(ctx, setup.p);
    proj.Predict(ctx, setup.lattice, setup.p, dt, false);
    return ctx;
}

/// One projection step of water at rest (depth kH, tank 0.2 m wide).
struct Column {
    testing::StageSetup setup{testing::Hydrostatic(kD0, kH, 0.2)};
    Projection proj;
    Real dt = 1e-3;
    std::vector<Vec2> x0;

    explicit Column(WallPressure wall, PressureSettings::WallAcceleration acceleration =
                                           PressureSettings::WallAcceleration::Normal) {
        setup.settings.pressure.wall = wall;
        setup.settings.pressure.wallAcceleration = acceleration;
        setup.settings.pressure.preconditioner = Preconditioner::Jacobi;
        x0 = setup.p.x;
        setup.Rebuild(NeighbourSkin(setup.settings, kD0, dt));
        const StageContext ctx = setup.Context();
        proj.MeasureLevelN(ctx, setup.p);
        proj.Predict(ctx, setup.lattice, setup.p, dt, false);
        proj.Assemble(ctx, setup.lattice, setup.p, dt);
        const PpeReport r = proj.Solve(setup.settings, setup.p);
        EXPECT_TRUE(r.converged);
        EXPECT_LT(r.residual, setup.settings.pressure.tolerance);
        proj.Correct(ctx, setup.p, dt);
    }
};

/// p ~ rho g depth within pTol rho g H and |u^{n+1}| within uTol dt g (the correction cancels
/// the gravity prediction u* = dt g) over the fluid at least `margin` (m) from the walls and
/// below the first two rows (the row under the Dirichlet one is the least accurate).
void ExpectHydrostatic(const Column& c, Real pTol, Real uTol, Real margin) {
    const ParticleArrays& p = c.setup.p;
    int checked = 0, surface = 0;
    Real maxError = 0, maxSpeed = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        const Real x = c.x0[i].x(), y = c.x0[i].y();
        if (p.surface[i]) {
            ++surface;
            EXPECT_GT(y, kH - kD0) << "surface flag inside the column at y = " << y;
            EXPECT_EQ(p.p[i], 0);  // Dirichlet
            continue;
        }
        if (x < margin || x > 0.2 - margin || y < margin || y > kH - 2 * kD0) continue;
        // The depth from the Dirichlet row half a spacing below the top.
        const Real depth = kH - 0.5 * kD0 - y;
        maxError = std::max(maxError, std::abs(p.p[i] - kRho * kG * depth));
        maxSpeed = std::max(maxSpeed, p.u[i].norm());
        ++checked;
    }
    EXPECT_EQ(surface, 20);  // exactly the top row of 0.2 / d0 particles
    EXPECT_GT(checked, 200);
    EXPECT_LT(maxError, pTol * kRho * kG * kH) << "max |p - rho g depth| " << maxError;
    EXPECT_LT(maxSpeed, uTol * c.dt * kG) << "max|u^{n+1}| " << maxSpeed;
}

TEST(Projection, HydrostaticColumnExtrapolatedWalls) {
    const Column c(WallPressure::Extrapolated);
    ExpectHydrostatic(c, 0.03, 0.05, 0);
    // Wall pressure behind the floor continues the hydrostatic profile.
    const ParticleArrays& p = c.setup.p;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Wall || p.x[i].x() < 0.05 || p.x[i].x() > 0.15 ||
            p.x[i].y() > 0)
            continue;
        const Real depth = kH - 0.5 * kD0 - p.x[i].y();
        EXPECT_NEAR(p.p[i], kRho * kG * depth, 0.03 * kRho * kG * kH);
    }
}

TEST(Projection, HydrostaticColumnWallRows) {
    // Wall rows from rest are rougher in one step next to the walls and corners.
    const Column c(WallPressure::PpeRows);
    ExpectHydrostatic(c, 0.08, 0.15, 2 * kD0);
}

TEST(Projection, CorrectedVelocityIsDivergenceFree) {
    // A divergent start without gravity: the column expands radially about its centre. After
    // one projection the HS rate Dn/Dt (the discrete -n div u) of the fluid interior is a
    // few per cent of that of the start.
    testing::StageSetup setup(testing::Hydrostatic(kD0, kH, 0.2));
    setup.settings.fluid.gravity = Vec2::Zero();
    setup.settings.scheme.densityRelaxation = 0;
    ParticleArrays& p = setup.p;
    const Real dt = 1e-3, a = 0.5;  // 1/s
    for (std::size_t i = 0; i < p.Size(); ++i)
        if (p.Type(i) == ParticleType::Fluid) p.u[i] = a * (p.x[i] - Vec2(0.1, 0.1));
    setup.Rebuild(NeighbourSkin(setup.settings, kD0, dt));
    std::vector<Real> before(p.Size()), after(p.Size());
    ComputeRate(setup.kernel, setup.grid, p, p.x, p.u, before, true);
    Projection proj;
    const StageContext ctx = setup.Context();
    proj.MeasureLevelN(ctx, p);
    proj.Predict(ctx, setup.lattice, p, dt, false);
    proj.Assemble(ctx, setup.lattice, p, dt);
    proj.Solve(setup.settings, p);
    proj.Correct(ctx, p, dt);
    ComputeRate(setup.kernel, setup.grid, p, p.x, p.u, after, true);
    Real maxBefore = 0, maxAfter = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid || p.n[i] < 0.999 * setup.lattice.n0) continue;
        // Away from the free surface and from the walls (the fluid-only rate there misses
        // the wall's share).
        if (p.x[i].y() > kH - 4 * kD0 || p.x[i].y() < 3 * kD0) continue;
        if (p.x[i].x() < 3 * kD0 || p.x[i].x() > 0.2 - 3 * kD0) continue;
        maxBefore = std::max(maxBefore, std::abs(before[i]));
        maxAfter = std::max(maxAfter, std::abs(after[i]));
    }
    EXPECT_GT(maxBefore, 0);
    EXPECT_LT(maxAfter, 0.03 * maxBefore) << "before " << maxBefore << ", after " << maxAfter;
}

/// scheme.relaxation_target = "position": the density relaxation's pressure is solved apart
/// and moves the positions alone. A still column without gravity, its interior squeezed by
/// 2 % about the centre: after one projection the velocities are bit for bit those of the
/// projection without relaxation (gamma = 0), while the positions move so that the squeezed
/// interior's number-density error falls by at least gamma / 2 of it (gamma = 0.05 corrects
/// that share per step; the free-surface row is Dirichlet).
TEST(Projection, PositionRelaxationMovesPositionsNotVelocities) {
    const Real dt = 1e-3;
    auto run = [&](Real gamma, RelaxationTarget target, Real* error) {
        testing::StageSetup setup(testing::Hydrostatic(kD0, kH, 0.2));
        setup.settings.fluid.gravity = Vec2::Zero();
        setup.settings.scheme.densityRelaxation = gamma;
        setup.settings.scheme.relaxationTarget = target;
        setup.settings.pressure.preconditioner = Preconditioner::Jacobi;
        ParticleArrays& p = setup.p;
        const Vec2 c(0.1, 0.1);
        for (std::size_t i = 0; i < p.Size(); ++i)
            if (p.Type(i) == ParticleType::Fluid && (p.x[i] - c).norm() < 0.05)
                p.x[i] = c + Real(0.98) * (p.x[i] - c);
        setup.Rebuild(NeighbourSkin(setup.settings, kD0, dt));
        Projection proj;
        const StageContext ctx = setup.Context();
        proj.MeasureLevelN(ctx, p);
        proj.Predict(ctx, setup.lattice, p, dt, false);
        proj.Assemble(ctx, setup.lattice, p, dt);
        EXPECT_TRUE(proj.Solve(setup.settings, p).converged);
        proj.Correct(ctx, p, dt);
        setup.Rebuild(NeighbourSkin(setup.settings, kD0, dt));
        Real e = 0;
        for (std::size_t i = 0; i < p.Size(); ++i)
            if (p.Type(i) == ParticleType::Fluid && (p.x[i] - c).norm() < 0.03)
                e = std::max(e, std::abs(p.n[i] / setup.lattice.n0 - 1));
        *error = e;
        return std::make_pair(p.x, p.u);
    };
    Real eNone = 0, ePos = 0;
    const auto [xNone, uNone] = run(0, RelaxationTarget::Velocity, &eNone);
    const auto [xPos, uPos] = run(0.05, RelaxationTarget::Position, &ePos);
    std::printf(
        "squeezed interior's largest |n / n0 - 1| after one step: %.4f without relaxation, "
        "%.4f with it on the positions\n",
        eNone, ePos);
    EXPECT_EQ(uPos, uNone);
    EXPECT_NE(xPos, xNone);
    EXPECT_GT(eNone, 0.03);
    EXPECT_LT(ePos, (1 - 0.05 / 2) * eNone) << "error " << ePos << " against " << eNone;
}

TEST(Projection, HydrostaticColumnAdamiGravityWalls) {
    // pressure.wall_acceleration = "gravity": Adami's g - a_w (fixed walls: g).
    const Column c(WallPressure::Extrapolated, PressureSettings::WallAcceleration::Gravity);
    ExpectHydrostatic(c, 0.03, 0.05, 0);
}

/// The predictor's viscous term for water sliding along the floor at u = (U, 0): the row next
/// to the floor of a free-slip wall feels nothing, of a no-slip wall it is slowed, more with
/// Adami's ghost velocities (wall and dummy layers mirrored) than with the wall layer at rest.
TEST(Projection, WallSlipActsInTheViscousTermOnly) {
    const Real U = 0.1, dt = 1e-3;
    auto bottomRowSpeed = [&](WallSlip slip, WallVelocity velocity) {
        SimulationSettings s = testing::Hydrostatic(kD0, kH, 0.2);
        s.fluid.gravity = Vec2::Zero();
        s.fluid.nu = 1e-2;  // strong enough to see in one step
        s.walls[0].slip = slip;
        s.scheme.wallVelocity = velocity;
        testing::StageSetup setup(s);
        for (std::size_t i = 0; i < setup.p.Size(); ++i)
            if (setup.p.Type(i) == ParticleType::Fluid) setup.p.u[i] = Vec2(U, 0);
        setup.Rebuild(NeighbourSkin(setup.settings, kD0, dt));
        Projection proj;
        const StageContext ctx = setup.Context();
        proj.MeasureLevelN(ctx, setup.p);
        proj.Predict(ctx, setup.lattice, setup.p, dt, false);
        // u* of the bottom-row particle in the middle of the floor.
        const std::size_t i = setup.FluidNearest(Vec2(0.105, 0.005));
        return proj.PredictedVelocities()[i].x();
    };
    const Real freeSlip = bottomRowSpeed(WallSlip::FreeSlip, WallVelocity::Ghost);
    const Real ghost = bottomRowSpeed(WallSlip::NoSlip, WallVelocity::Ghost);
    const Real atRest = bottomRowSpeed(WallSlip::NoSlip, WallVelocity::AtRest);
    EXPECT_NEAR(freeSlip, U, 1e-12 * U);
    EXPECT_LT(atRest, U * (1 - 1e-3));
    EXPECT_LT(ghost, atRest);
}

// The interface viscosity (scheme.interface_viscosity) on a heavy layer under light water, the
// particles given made-up velocities: it acts only on particles within a support of the jump,
// its pair forces cancel (momentum kept to round-off), it only takes kinetic energy out, the
// energy budget books exactly that as other work, water of one density gets none at all, nor
// does a jump whose k-epsilon eddy viscosity already exceeds nu_I.
TEST(Projection, InterfaceViscosityActsAtTheJumpOnlyKeepsMomentumAndDissipates) {
    const Real dt = 1e-3;
    auto predict = [&](Real heavy, Real alpha, PredictorEnergy* energy, Real nut = 0) {
        SimulationSettings s = testing::Hydrostatic(kD0, kH, 0.2);
        s.fluid.nu = 0;  // u* - u = dt (g + a_I)
        s.scheme.interfaceViscosity = alpha;
        if (nut > 0) s.turbulence.model = TurbulenceModelKind::KEpsilon;
        testing::StageSetup setup(s);
        if (nut > 0) setup.p.nut.assign(setup.p.Size(), nut);
        for (std::size_t i = 0; i < setup.p.Size(); ++i) {
            if (setup.p.Type(i) != ParticleType::Fluid) continue;
            const Vec2 x = setup.p.x[i];
            if (x.y() < 0.1) setup.p.rho[i] = heavy;
            setup.p.u[i] = Vec2(0.01 * std::sin(400 * x.x() + 7 * x.y()),
                                0.01 * std::cos(300 * x.y() - 5 * x.x()));
        }
        Projection proj;
        PredictOn(setup, proj, dt);
        const std::vector<Vec2>& a = proj.InterfaceAcceleration();
        if (energy)
            *energy =
                MeasurePredictor(setup.p, proj.PredictedVelocities(), a, kD0, s.fluid.gravity, dt);
        Vec2 momentum = Vec2::Zero(), scale = Vec2::Zero();
        Real power = 0, farthest = 0;
        for (std::size_t i = 0; i < a.size(); ++i) {
            const Real m = setup.p.rho[i] * kD0 * kD0;
            momentum += m * a[i];
            scale += m * a[i].cwiseAbs();
            power += m * setup.p.u[i].dot(a[i]);
            if (a[i].norm() > 0) farthest = std::max(farthest, std::abs(setup.p.x[i].y() - 0.1));
            if (setup.p.Type(i) != ParticleType::Fluid) continue;
            const Vec2 du = proj.PredictedVelocities()[i] - setup.p.u[i];
            EXPECT_NEAR((du - dt * (s.fluid.gravity + a[i])).norm(), 0, 1e-15) << i;
        }
        struct Result {
            std::size_t acting;
            Vec2 momentum, scale;
            Real power, farthest;
        };
        return Result{a.size(), momentum, scale, power, farthest};
    };
    PredictorEnergy e;
    const auto r = predict(1300, 0.1, &e);
    ASSERT_GT(r.acting, 0u);
    EXPECT_GT(r.scale.norm(), 0);
    EXPECT_LT(r.momentum.cwiseAbs().maxCoeff(), 1e-12 * r.scale.maxCoeff());
    EXPECT_LT(r.power, 0);  // it takes kinetic energy out
    // Particles within a support (2 h = 2.4 d0) of the other density, and their partners.
    EXPECT_LT(r.farthest, 2 * 2.4 * kD0);
    EXPECT_GT(e.interface, 0);
    EXPECT_NEAR(e.interface, -r.power * dt, 1e-2 * std::abs(r.power * dt));
    EXPECT_EQ(predict(1000, 0.1, nullptr).acting, 0u);  // one density: nothing
    EXPECT_EQ(predict(1300, 0, nullptr).acting, 0u);    // switched off
    // Under k-epsilon an eddy viscosity above nu_I (here 1e-2 m^2/s) leaves nothing to add.
    EXPECT_EQ(predict(1300, 0.1, nullptr, 1e-2).scale.norm(), 0);
}

// The path density (scheme.pair_density = "path") of pairs across a one-spacing density jump on
// the lattice: every pair whose segment crosses the jump once at its middle, the vertical one and
// the diagonals through the corner four cells share, gets the mean of the two densities, and a
// pair and its mirror image get the same. At those corners the crossings tie; taking the lowest
// index there left the walk in a cell the segment only touched (a diagonal got 1300, the heavy
// side's density) and the walled tank drifted along its interface.
TEST(Projection, PathDensityAcrossALatticeJumpIsTheMeanAndMirrorSymmetric) {
    SimulationSettings s = testing::Hydrostatic(kD0, kH, 0.2);
    testing::StageSetup setup(s);
    for (std::size_t i = 0; i < setup.p.Size(); ++i)
        if (setup.p.Type(i) == ParticleType::Fluid && setup.p.x[i].y() < 0.1) setup.p.rho[i] = 1300;
    Projection proj;
    const StageContext ctx = PredictOn(setup, proj, 1e-3);
    const auto pairAt = [&](const Vec2& a, const Vec2& b) {
        const auto i = static_cast<std::int32_t>(setup.FluidNearest(a));
        const auto j = static_cast<std::int32_t>(setup.FluidNearest(b));
        for (auto q = ctx.grid.Begin(i); q < ctx.grid.End(i); ++q)
            if (ctx.grid.Data()[q] == j) return proj.PairRho(i, j, q);
        ADD_FAILURE() << "no pair";
        return Real(0);
    };
    const Real heavy = 0.095, light = 0.105, x = 0.105;
    for (const Real dx : {0.0, 0.01, 0.02}) {
        const Real right = pairAt(Vec2(x, heavy), Vec2(x + dx, light));
        const Real left = pairAt(Vec2(x, heavy), Vec2(x - dx, light));
        EXPECT_NEAR(right, 1150, 1e-9) << "dx = " << dx;
        EXPECT_EQ(right, left) << "dx = " << dx;
        EXPECT_EQ(pairAt(Vec2(x + dx, light), Vec2(x, heavy)), right) << "dx = " << dx;
    }
    // Two rows up: the jump a quarter of the way along (1300 for 1/4, 1000 for 3/4).
    EXPECT_NEAR(pairAt(Vec2(x, heavy), Vec2(x + 0.01, light + 0.01)), 1075, 1e-9);
    EXPECT_EQ(pairAt(Vec2(x, heavy), Vec2(x + 0.01, light + 0.01)),
              pairAt(Vec2(x, heavy), Vec2(x - 0.01, light + 0.01)));
}

}  // namespace
}  // namespace nigori

namespace nigori {
namespace {

/// Surface flags after Predict of the still column with the fluid particles moved by `move`.
std::vector<std::uint8_t> SurfaceFlags(SurfaceDetection detection,
                                       const std::function<void(testing::StageSetup&)>& move) {
    testing::StageSetup setup(testing::Hydrostatic(kD0, kH, 0.2));
    setup.settings.freeSurface.detection = detection;
    move(setup);
    Projection proj;
    PredictOn(setup, proj, 1e-4);
    return setup.p.surface;
}

// A particle deep in the water whose four nearest neighbours stand 0.1 d0 further off has
// n* below 0.97 n0 with its neighbours all round it: MPS's n* < 0.97 n0 makes it a free surface
// (p = 0 in the middle of the column), the asymmetric detection does not, and still flags
// the whole top row and nothing else.
TEST(Projection, ARarefiedParticleInsideTheFluidIsNotAFreeSurface) {
    std::size_t centre = 0;
    const auto spread = [&](testing::StageSetup& s) {
        centre = s.FluidNearest(Vec2(0.105, 0.105));
        for (std::size_t j = 0; j < s.p.Size(); ++j) {
            const Vec2 d = s.p.x[j] - s.p.x[centre];
            if (s.p.Type(j) == ParticleType::Fluid && j != centre && d.norm() < 1.01 * kD0)
                s.p.x[j] += 0.1 * d;
        }
    };
    const std::vector<std::uint8_t> mps = SurfaceFlags(SurfaceDetection::NumberDensity, spread);
    const std::vector<std::uint8_t> asym = SurfaceFlags(SurfaceDetection::Asymmetric, spread);
    EXPECT_EQ(mps[centre], 1);
    EXPECT_EQ(asym[centre], 0);
    testing::StageSetup ref(testing::Hydrostatic(kD0, kH, 0.2));
    int inside = 0, top = 0;
    for (std::size_t i = 0; i < ref.p.Size(); ++i) {
        if (ref.p.Type(i) != ParticleType::Fluid) continue;
        if (ref.p.x[i].y() > kH - kD0) {
            EXPECT_EQ(asym[i], 1) << "top row at x = " << ref.p.x[i].x();
            ++top;
        } else {
            inside += asym[i];
        }
    }
    EXPECT_EQ(top, 20);
    EXPECT_EQ(inside, 0) << "asymmetric flags inside the column";
}

}  // namespace
}  // namespace nigori

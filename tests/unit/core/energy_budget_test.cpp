// The energy budget (core/energy_budget.h, OUT/energy.csv): the measures on hand-made states,
// the budget closing on a dam break, every stage bracketed (without gravity the budget error
// is the pressure work to round-off) and the budget reading, never writing, the state.
#include "core/energy_budget.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/simulation.h"
#include "tests/support/test_cases.h"

namespace nigori {
namespace {

TEST(EnergyBudget, MeasuresFluidParticlesOnlyWithTheirDensity) {
    ParticleArrays p;
    p.Add(Vec2(0.5, 2.0), ParticleType::Fluid, 1000.0, 0);
    p.Add(Vec2(1.0, 3.0), ParticleType::Fluid, 1500.0, 0);
    p.Add(Vec2(9.0, 9.0), ParticleType::Wall, 1000.0, 1);
    p.Add(Vec2(9.0, 9.0), ParticleType::Retired, 1000.0, 0);
    p.u[0] = Vec2(1, 0);
    p.u[1] = Vec2(0, 2);
    p.u[2] = p.u[3] = Vec2(5, 5);
    const Real d0 = 0.1;
    const Vec2 g(0, -10);
    const MechanicalEnergy e = MeasureMechanicalEnergy(p, d0, g, 1000.0);
    // m = rho d0^2: 10 and 15 kg/m.
    EXPECT_NEAR(e.kinetic, 0.5 * 10 * 1 + 0.5 * 15 * 4, 1e-12);
    EXPECT_NEAR(e.potential, 10 * 10 * 2.0 + 15 * 10 * 3.0, 1e-12);
    EXPECT_NEAR(e.buoyant, 5 * 10 * 3.0, 1e-12);  // only the denser one, by its excess

    // The predictor: dKE exact, G = sum m (u + du/2) . g dt.
    std::vector<Vec2> uStar = p.u;
    const Real dt = 0.01;
    uStar[0] += Vec2(0.3, -0.1);
    uStar[1] += Vec2(-0.2, 0.4);
    uStar[2] += Vec2(100, 100);  // a wall: not counted
    const PredictorEnergy pr = MeasurePredictor(p, uStar, {}, d0, g, dt);
    p.u = uStar;
    const MechanicalEnergy star = MeasureMechanicalEnergy(p, d0, g, 1000.0);
    EXPECT_NEAR(pr.dKinetic, star.kinetic - e.kinetic, 1e-12);
    EXPECT_NEAR(pr.kineticStar, star.kinetic, 1e-12);
    const double g0 = 10 * ((1 + 0.15) * 0 + (0 - 0.05) * -10) * dt;
    const double g1 = 15 * ((0 - 0.1) * 0 + (2 + 0.2) * -10) * dt;
    EXPECT_NEAR(pr.gravity, g0 + g1, 1e-12);
}

struct BudgetRun {
    EnergyReport first, last;
};

/// Runs s for `steps` steps; the energy report at the start and at the end. With a velocity
/// u0 (m/s), the fluid starts moving with it (the budget started again at that state, as
/// Restore does for a checkpoint without energy counters).
BudgetRun RunSteps(const SimulationSettings& s, int steps, const Vec2& u0 = Vec2::Zero()) {
    Simulation sim(s);
    if (!u0.isZero(0)) {
        ParticleArrays& p = sim.Particles();
        for (std::size_t i = 0; i < p.Size(); ++i)
            if (p.Type(i) == ParticleType::Fluid) p.u[i] = u0;
        SimulationCounters c = sim.Counters();
        c.energy.since = -1;
        sim.Restore(c);
    }
    BudgetRun r;
    r.first = sim.Energy();
    for (int i = 0; i < steps; ++i) {
        const StepStatus st = sim.Step();
        EXPECT_EQ(StepStatus(st & (NonFinite | TimeStepTooSmall)), StepOk) << "step " << i;
    }
    r.last = sim.Energy();
    return r;
}

void Print(const char* name, const EnergyReport& e) {
    const EnergyCounters& b = e.budget;
    std::printf(
        "%s t = %.4f s: PE released %.6g, KE %.6g, viscous %.6g, ds %.6g, shifting %.6g, "
        "other %.6g, pressure %.6g, sediment %.6g, gravity %.6g, budget_error %.6g J/m\n",
        name, static_cast<double>(e.time), b.potential0 - e.now.potential, e.now.kinetic,
        static_cast<double>(b.viscous), static_cast<double>(b.ds), static_cast<double>(b.shifting),
        static_cast<double>(b.other), static_cast<double>(b.pressure),
        static_cast<double>(b.sediment), static_cast<double>(b.gravity), e.BudgetError());
}

TEST(EnergyBudget, StartsAtTheInitialStateWithZeroTerms) {
    Simulation sim(testing::DamBreak(5));
    const EnergyReport e = sim.Energy();
    EXPECT_EQ(e.budget.since, 0);
    EXPECT_EQ(e.budget.potential0, static_cast<Real>(e.now.potential));
    EXPECT_EQ(e.budget.kinetic0, 0);
    EXPECT_GT(e.now.potential, 0);
    EXPECT_EQ(e.BudgetError(), 0);
}

/// The dam break (L/10 in a closed tank), 200 steps to t = 0.173 s. The PE released goes into
/// KE and the listed terms up to budget_error, which is the pressure correction's work plus the
/// time error of the move (energy_budget.h).
/// Measured (x86-64, GCC, release), the default numerics (DS and shifting): PE released 28.65
/// J/m, KE 27.43, DS 1.44, shifting 0.145, viscous 0.0052, pressure work -0.29 (the approximate
/// projection of the shifted particles gives back 1 % of the PE released), budget_error -0.37
/// = 1.3 %; budget_error - pressure work = -0.075 J/m = 0.26 %. Without shifting (to
/// t = 0.158 s): PE released 25.29, KE 23.38, DS 1.60, pressure work 0.36, budget_error 0.30 =
/// 1.2 %, budget_error - pressure work = -0.2 %. Bounds: 16 % and 1.5 %.
void ExpectDamBreakBudgetCloses(bool shifting) {
    SimulationSettings s = testing::DamBreakClosed(10);
    s.scheme.shifting = shifting;
    // Without shifting DS is the interior's only stabiliser (the scheme before shifting): with
    // DS near the free surface alone it puts energy in (-2.0 J/m by t = 0.188 s).
    if (!shifting) s.scheme.dsZone = DsZone::Everywhere;
    const BudgetRun r = RunSteps(s, 200);
    Print(shifting ? "dam break" : "dam break, no shifting", r.last);
    const EnergyReport& e = r.last;
    const double released = e.budget.potential0 - e.now.potential;
    EXPECT_GT(e.time, 0.15);
    EXPECT_GT(released, 5.0);  // J/m: the column has collapsed
    EXPECT_GT(e.now.kinetic, 0.5 * released);
    EXPECT_GT(e.budget.viscous, 0);
    EXPECT_GT(e.budget.ds, 0);
    if (shifting) {
        EXPECT_GT(e.budget.shifting, 0);
    } else {
        // The projection alone only takes energy out (u^{n+1} is u* less a gradient).
        EXPECT_GT(e.budget.pressure, 0);
    }
    EXPECT_LT(std::abs(e.BudgetError()), 0.16 * released);
    // What the listed terms and the pressure work leave is the time error of the move.
    EXPECT_LT(std::abs(e.BudgetError() - e.budget.pressure), 0.015 * released);
}

TEST(EnergyBudget, DamBreakBudgetCloses) { ExpectDamBreakBudgetCloses(true); }

TEST(EnergyBudget, DamBreakBudgetClosesWithoutShifting) { ExpectDamBreakBudgetCloses(false); }

/// Without gravity PE is constant, so every change of KE must be one of the terms: the budget
/// error is then the pressure work up to round-off (no stage escapes the brackets). A
/// turbid column (Model-2, no settling without gravity) with shifting, DS everywhere and
/// k-epsilon, thrown at 1 m/s onto the floor of a closed tank.
TEST(EnergyBudget, WithoutGravityTheBudgetErrorIsThePressureWork) {
    SimulationSettings s = testing::DamBreakClosed(8);
    s.fluid.gravity = Vec2::Zero();
    s.fluidBlocks[0].concentration = 0.05;
    s.sediment.model = SettlingModelKind::Model2;
    s.turbulence.model = TurbulenceModelKind::KEpsilon;
    s.scheme.shifting = true;
    const BudgetRun r = RunSteps(s, 80, Vec2(0.3, -1.0));
    Print("no gravity", r.last);
    const EnergyReport& e = r.last;
    EXPECT_EQ(e.now.potential, 0);
    EXPECT_EQ(e.budget.gravity, 0);
    EXPECT_GT(e.budget.kinetic0, 0);
    EXPECT_LT(e.now.kinetic, e.budget.kinetic0);  // the impact took energy out
    EXPECT_NE(e.budget.ds, 0);
    EXPECT_NE(e.budget.shifting, 0);
    EXPECT_NEAR(e.BudgetError(), e.budget.pressure, 1e-9 * e.budget.kinetic0);
    // No gravity, no PE of either kind: the buoyant work of each stage is its work.
    EXPECT_EQ(e.now.buoyant, 0);
    EXPECT_EQ(e.budget.dsBuoyant, e.budget.ds);
    EXPECT_EQ(e.budget.shiftingBuoyant, e.budget.shifting);
    EXPECT_EQ(e.budget.otherBuoyant, e.budget.other);
    EXPECT_EQ(e.budget.sedimentBuoyant, e.budget.sediment);
    EXPECT_NEAR(e.BuoyantBudgetError(), e.BudgetError(), 1e-12 * e.budget.kinetic0);
}

/// A 10 % lock exchange (1 cm, lock 0.1 m of a channel 0.4 m long and 0.1 m deep), 150 steps.
/// The buoyant budget error is the projection's buoyant work to the time error of the move, and
/// the projection's work measured on its own leaves only that.
/// Measured (x86-64, GCC, release), the defaults, t = 0.431 s: buoyant release 0.0924 J/m, KE
/// 0.0715, DS 0.0072, shifting -0.0033, projection 0.0164 (17.8 % of the release),
/// buoyant_budget_error 0.0169, buoyant_time_error 0.00046 (0.50 %; it grows with dt times the
/// acceleration, here that of a 10 % current). Bounds: the time error within 1.5 % of the
/// release, the projection within 2 % of the release of the budget error.
TEST(EnergyBudget, LockExchangeProjectionWorkIsTheBuoyantBudgetError) {
    SimulationSettings s = testing::Hydrostatic(0.01, 0.1, 0.4);
    s.fluidBlocks[0].lower = Vec2(0.1, 0);
    s.fluidBlocks.insert(s.fluidBlocks.begin(), {"lock", Vec2(0, 0), Vec2(0.1, 0.1), 1100.0});
    const BudgetRun r = RunSteps(s, 150);
    const EnergyReport& e = r.last;
    const double released = e.budget.buoyant0 - e.now.buoyant;
    std::printf(
        "lock t = %.4f s: buoyant release %.6g, KE %.6g, DS %.6g, shifting %.6g, "
        "projection %.6g, buoyant_budget_error %.6g, buoyant_time_error %.6g J/m\n",
        static_cast<double>(e.time), released, e.now.kinetic,
        static_cast<double>(e.budget.dsBuoyant), static_cast<double>(e.budget.shiftingBuoyant),
        static_cast<double>(e.budget.projectionBuoyant), e.BuoyantBudgetError(),
        e.BuoyantTimeError());
    EXPECT_GT(released, 0.01);  // J/m: the current has formed
    EXPECT_GT(e.now.kinetic, 0.5 * released);
    EXPECT_NE(e.budget.projectionBuoyant, 0);
    EXPECT_NEAR(e.BuoyantTimeError(), 0, 0.015 * released);
    EXPECT_NEAR(e.budget.projectionBuoyant, e.BuoyantBudgetError(), 0.02 * released);
}

/// A state restored from a checkpoint older than the projection's counter (NaN) books the
/// budget error so far to the projection: the time error starts from zero there.
TEST(EnergyBudget, RestoreWithoutProjectionWorkBooksTheBudgetErrorToIt) {
    SimulationSettings s = testing::Hydrostatic(0.01, 0.1, 0.4);
    s.fluidBlocks[0].lower = Vec2(0.1, 0);
    s.fluidBlocks.insert(s.fluidBlocks.begin(), {"lock", Vec2(0, 0), Vec2(0.1, 0.1), 1100.0});
    Simulation sim(s);
    for (int i = 0; i < 40; ++i) sim.Step();
    SimulationCounters c = sim.Counters();
    const double error = sim.Energy().BuoyantBudgetError();
    ASSERT_NE(error, 0);
    c.energy.projectionBuoyant = std::nan("");
    sim.Restore(c);
    const EnergyReport e = sim.Energy();
    EXPECT_EQ(e.budget.since, 0);  // the budget goes on, not started again
    EXPECT_NEAR(e.budget.projectionBuoyant, error, 1e-12);
    EXPECT_NEAR(e.BuoyantTimeError(), 0, 1e-12);
}

/// Still water without viscosity: the predictor adds exactly g dt, so no viscous work.
TEST(EnergyBudget, InviscidPredictorDoesNoViscousWork) {
    SimulationSettings s = testing::Hydrostatic(0.05);
    s.fluid.nu = 0;
    const BudgetRun r = RunSteps(s, 20);
    Print("hydrostatic", r.last);
    EXPECT_GT(r.last.budget.gravity, 0);
    EXPECT_LT(std::abs(r.last.budget.viscous), 1e-9 * r.last.budget.gravity);
}

TEST(EnergyBudget, IsReproducibleBitForBit) {
    // Two runs of the same case give the same report bit for bit (the sums are serial); the
    // state pins (tests/unit/replay/state_pin_test.cpp) check that the state is untouched.
    const SimulationSettings s = testing::DamBreak(6);
    const BudgetRun a = RunSteps(s, 15), b = RunSteps(s, 15);
    EXPECT_EQ(a.last.now.potential, b.last.now.potential);
    EXPECT_EQ(a.last.now.kinetic, b.last.now.kinetic);
    EXPECT_EQ(a.last.budget.viscous, b.last.budget.viscous);
    EXPECT_EQ(a.last.budget.pressure, b.last.budget.pressure);
    EXPECT_EQ(a.last.BudgetError(), b.last.BudgetError());
}

}  // namespace
}  // namespace nigori

#pragma once
/// The mechanical-energy budget of a lineage (issue 14 item 6, OUT/energy.csv): the potential
/// and kinetic energy of the fluid and, cumulative since the lineage started, the work of each
/// stage of the time step. All energies are J/m (2-D: per metre of span).
///
/// Fluid particles only, with the mass m_i = rho_i d0^2 of the particle's current material
/// density: KE = 1/2 sum m |u|^2, PE = -sum m g . x (g = fluid.gravity). Each work term is
/// the change of mechanical energy across its stage with the sign flipped, so it is positive
/// where the stage takes mechanical energy out of the flow:
/// - viscous: the predictor u* = u^n + dt (g + nu lap u (+ eddy stress)) less gravity's part,
///   -(dKE_pred - G) with dKE_pred = sum m (u^n + du/2) . du (exact for du = u* - u^n) and
///   G = sum m (u^n + du/2) . g dt;
/// - pressure: the correction u* -> u^{n+1}, KE* - KE^{n+1};
/// - ds, shifting, other (the wall guard: moved particles, removed normal velocity, and the
///   KE + PE of particles it retires; and the predictor's interface viscosity, a stabiliser,
///   1/2 sum m (|u* - dt a_I|^2 - |u*|^2), taken out of viscous), sediment (settling changing
///   rho and C): -(dKE + dPE) across the stage.
/// The same four stages also book their buoyant work (the *Buoyant counters): -(dKE + dPE_b)
/// across the stage with the buoyant PE_b = -sum (rho - rho0) d0^2 g . x in place of PE. In a
/// density current of a few per cent the rho0 part of PE, -rho0 d0^2 g . sum x, is hundreds of
/// times the released buoyant PE and moves with the particles' mean height (a micrometre of it
/// is a fifth of a lock exchange's release), so a stabiliser's cost to the current is its
/// buoyant work; buoyant_budget_error closes the Boussinesq budget with them. It is, to the
/// time error of the move, the projection's buoyant work, which is also measured on its own
/// (projectionBuoyant), so that buoyant_time_error checks that nothing is left unbooked.
/// gravity is G itself, the work gravity does on the velocities (positive when the flow
/// falls). G and the pressure work both hold the fractional step's 1/2 m |g dt|^2 per step
/// (u* carries g dt that the correction takes back where the pressure balances gravity), so in
/// still water both grow by O(dt) while the budget stays closed.
///
/// Why budget_error closes: per step, -(dKE + dPE) = viscous + pressure + ds + shifting +
/// other + sediment + (released PE of the move - G), so budget_error = (PE0 - PE) - (KE - KE0)
/// - viscous - ds - shifting - other - sediment = pressure + sum (released PE of the move - G):
/// the projection's work (zero for an exactly incompressible flow in fixed walls) plus the
/// time-discretisation error of the move.
///
/// The sums are serial, in index order (bit-identical for any thread count), in double.
/// PE0 is measured with the gravity of the budget's start: a branch that changes
/// physics.gravity shows the change of PE's definition in budget_error.
#include <vector>

#include "particles.h"

namespace nigori {

/// J/m, the cumulative terms of the budget (part of SimulationCounters: checkpointed, so a
/// resumed run or a branch continues them; not in the state hash).
struct EnergyCounters {
    Real viscous = 0;     ///< J/m, removed by viscosity and the eddy stress (predictor)
    Real ds = 0;          ///< J/m, removed by DS
    Real shifting = 0;    ///< J/m, removed by particle shifting
    Real other = 0;       ///< J/m, removed by the wall guard and retirements
    Real pressure = 0;    ///< J/m, removed by the pressure correction
    Real sediment = 0;    ///< J/m, removed by the sediment stage (rho and C change)
    Real gravity = 0;     ///< J/m, work of gravity on the velocities (put into KE)
    Real potential0 = 0;  ///< J/m, PE when the budget started
    Real kinetic0 = 0;    ///< J/m, KE when the budget started
    Real buoyant0 = 0;    ///< J/m, buoyant PE (MechanicalEnergy::buoyant) when it started
    /// s, simulated time at which the budget started: the start of the lineage, or the state
    /// restored from a checkpoint older than these counters (format version < 4). < 0: not
    /// started yet (Simulation::Restore starts it at the restored state).
    Real since = 0;
    Real dsBuoyant = 0;        ///< J/m, buoyant work of DS (-(dKE + dPE_b) across it)
    Real shiftingBuoyant = 0;  ///< J/m, buoyant work of particle shifting
    Real otherBuoyant = 0;     ///< J/m, buoyant work of the wall guard and retirements
    Real sedimentBuoyant = 0;  ///< J/m, buoyant work of the sediment stage
    /// J/m, buoyant work of the projection (MeasureProjectionBuoyant): what the pressure
    /// correction takes out of KE + PE_b. Zero for an exactly incompressible flow in fixed walls;
    /// the density relaxation and the divergence the stabilisers leave make it the scheme's
    /// third numerical term beside DS and shifting. NaN after restoring a checkpoint of format
    /// version < 7 until Simulation::Restore sets it.
    Real projectionBuoyant = 0;
};

/// J/m, the mechanical energy of the fluid.
struct MechanicalEnergy {
    double potential = 0;  ///< PE = -sum m g . x
    double kinetic = 0;    ///< KE = 1/2 sum m |u|^2
    /// The part of PE of the density differences: -sum (rho - rho0) d0^2 g . x, the potential
    /// energy that drives a density current (available PE). PE - buoyant is the rho0 part,
    /// which changes with the volume of the fluid (the particles' mean height) only.
    double buoyant = 0;
    double Total() const { return potential + kinetic; }
};

/// PE, KE and buoyant PE of the fluid particles of p (spacing d0 in m, gravity g in m/s^2,
/// reference density rho0 in kg/m^3).
MechanicalEnergy MeasureMechanicalEnergy(const ParticleArrays& p, Real d0, const Vec2& g,
                                         Real rho0);

/// J/m, what the predictor did to the kinetic energy of the fluid.
struct PredictorEnergy {
    double dKinetic = 0;     ///< KE* - KE^n, as sum m (u^n + du/2) . du
    double gravity = 0;      ///< G = sum m (u^n + du/2) . g dt
    double kineticStar = 0;  ///< KE* = 1/2 sum m |u*|^2
    /// J/m, what the interface viscosity took out: 1/2 sum m (|u* - dt a_I|^2 - |u*|^2)
    /// (booked as other work; part of KE* - KE^n)
    double interface = 0;
};

/// From u^n (p.u, before the correction) and the predicted uStar (m/s), dt in s; interfaceAccel
/// (m/s^2) the interface viscosity's part of (u* - u^n) / dt, empty where it did not act.
PredictorEnergy MeasurePredictor(const ParticleArrays& p, const std::vector<Vec2>& uStar,
                                 const std::vector<Vec2>& interfaceAccel, Real d0, const Vec2& g,
                                 Real dt);

/// J/m, the buoyant work of one pressure correction: sum_i [m_i (u*_i - u_i) - V rho0 g dt] .
/// (u^n_i + u_i) / 2 over the fluid particles of p, whose velocities p.u are u^{n+1} (after the
/// correction); uLevelN holds u^n and uStar the predicted velocities (m/s). m (u* - u) = V dt
/// <grad p / rho_ij> rho_i is the correction's impulse and V rho0 g dt that of the hydrostatic
/// pressure of the reference density, so this is sum V dt grad p' . u-bar with p' = p - rho0 g .
/// x (the Boussinesq pressure), taken with the step's mean velocity: zero for a divergence-free
/// u in fixed walls, and with it the buoyant budget closes to the time error of the move
/// (EnergyReport::BuoyantTimeError, about 1e-4 of the release in a lock exchange).
double MeasureProjectionBuoyant(const ParticleArrays& p, const std::vector<Vec2>& uLevelN,
                                const std::vector<Vec2>& uStar, Real d0, const Vec2& g, Real rho0,
                                Real dt);

/// One row of OUT/energy.csv: the state's PE and KE with the counters.
struct EnergyReport {
    Real time = 0;  ///< s
    MechanicalEnergy now;
    EnergyCounters budget;
    /// J/m, (PE0 - PE) - (KE - KE0) - viscous - ds - shifting - other - sediment.
    double BudgetError() const;
    /// J/m, the Boussinesq budget: (PE_b0 - PE_b) - (KE - KE0) - viscous - dsBuoyant -
    /// shiftingBuoyant - otherBuoyant - sedimentBuoyant. It holds the projection's work less
    /// gravity's work on the rho0 part of the mass (both zero for an incompressible flow in
    /// fixed walls) and the time error of the move.
    double BuoyantBudgetError() const;
    /// J/m, what the buoyant budget leaves once the projection's work is booked too:
    /// BuoyantBudgetError() - projectionBuoyant, the time error of the move (gravity's work on
    /// the step's mean velocity against the PE released by moving with u^{n+1}).
    double BuoyantTimeError() const;
};

}  // namespace nigori

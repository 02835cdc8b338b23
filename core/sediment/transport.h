#pragma once
/// The sediment transport stage (turbidity.md §1.3, §1.4, §2, §6): settling and diffusion
/// transfers through a settling model, the positivity limiter, deposition into the bed and
/// pick-up, and the formulas of the bed exchange.
#include <cstdint>
#include <vector>

#include "core/sediment/settling_model.h"
#include "core/sediment/work.h"
#include "core/stage_context.h"

namespace nigori {

/// Pick-up flux p_s (m/s, sediment volume per bed area and time) of Nielsen (1992) / van Rijn
/// (1984), paper eq. 7: C_p ((tau* - tau*c)/tau*c)^1.5 (s - 1)^0.6 g^0.6 d^0.8 / nu^0.2, 0 for
/// tau* <= tau*c. s = rho_s / rho_l.
Real PickupFlux(Real tauStar, Real tauC, Real cp, Real s, Real g, Real d50, Real nu);

/// Shields number tau* = u*^2 / ((s - 1) g d50) from the tangential speed ut (m/s) at distance
/// y (m) from the bed, by the method of p.shields (turbidity.md §2.4; the smooth log law is
/// SmoothWallFriction of wall_law.h).
Real ShieldsNumber(const SedimentSettings& sed, Real ut, Real y, Real s, Real g, Real nu);

/// Lattice values of the operators (for sediment.lattice_normalisation): the factor-2 upwind
/// settling operator applied to C = z with u_s = (0, -1) (exact: 1), and the HL Laplacian of
/// r^2 (exact: 4), both on the square lattice of the kernel.
struct LatticeFactors {
    Real settling = 1;
    Real laplacian = 4;
};
LatticeFactors ComputeLatticeFactors(const WendlandKernel& k, Real d0);

/// The whole sediment stage at level n+1 (isph.md §14 step 12): filtered acceleration (if
/// the model needs it), settling velocities, settling + diffusion transfers with the
/// limiter, deposition into wall particles, pick-up, and the mixture density
/// rho += (rho_s - rho0) dC.
void AdvanceSediment(const StageContext& ctx, const SettlingModel& model,
                     const LatticeFactors& lattice, const std::vector<Vec2>& uOld, Real dt,
                     ParticleArrays& p, SedimentWork& w);

/// Step 1 of AdvanceSediment: the filtered fluid acceleration p.accel (turbidity.md §3.2) from
/// the level-n velocities uOld.
void UpdateFilteredAcceleration(const StageContext& ctx, const std::vector<Vec2>& uOld, Real dt,
                                ParticleArrays& p, SedimentWork& w);
/// Steps 2 to 6 of AdvanceSediment for the grains of ctx.settings.sediment (d50, rho_s) held
/// in p.c and p.deposit: one grain size, or one class of several (SedimentStage swaps the
/// class's arrays in and sets w's class members).
void AdvanceSedimentClass(const StageContext& ctx, const SettlingModel& model,
                          const LatticeFactors& lattice, Real dt, ParticleArrays& p,
                          SedimentWork& w);

/// For every dummy particle, the wall particle (same wall) nearest to it; walls map to
/// themselves, everything else to -1.
std::vector<std::int32_t> DepositOwners(const ParticleArrays& p, const NeighbourGrid& grid,
                                        Real radius);

}  // namespace nigori

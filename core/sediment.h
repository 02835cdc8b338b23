#pragma once
/// Suspended sediment (turbidity.md): settling models behind one interface chosen by name
/// (sediment.model = "none" | "model_1" | "model_2"), and the formulas they share.
///
/// DC/Dt = -div(u_s C) + div(D grad C) + Q (paper eq. 1) on fluid particles. Transfers are
/// pairwise and antisymmetric, so sum V C + sum deposit is conserved to round-off; a
/// Kristof-style limiter keeps C >= 0; wall (bed) particles only accept (deposition) and give
/// back by pick-up only what was deposited on them.
#include <memory>
#include <string>
#include <vector>

#include "stage_context.h"

namespace nigori {

/// Single-grain settling speed w (m/s) under a driving acceleration of magnitude G (m/s^2):
/// w f(Re_p) = d^2 (rho_s - rho_l) G / (18 rho_l nu), Re_p = w d / nu (turbidity.md §3.2;
/// G = |Du/Dt - g|, = g at rest). law must not be Auto.
Real SettlingSpeed(Real d50, Real rhoS, Real rhoL, Real nu, Real G, DragLaw law);

/// The drag law a model uses when sediment.drag = "auto": stokes for Model-1 (the paper's
/// Stokes law), linear for Model-2 (the paper's eq. 4 as written).
DragLaw EffectiveDrag(const SedimentSettings& s, SettlingModelKind model);

/// Pick-up flux p_s (m/s, sediment volume per bed area and time) of Nielsen (1992) / van Rijn
/// (1984), paper eq. 7: C_p ((tau* - tau*c)/tau*c)^1.5 (s - 1)^0.6 g^0.6 d^0.8 / nu^0.2, 0 for
/// tau* <= tau*c. s = rho_s / rho_l.
Real PickupFlux(Real tauStar, Real tauC, Real cp, Real s, Real g, Real d50, Real nu);

/// Shields number tau* = u*^2 / ((s - 1) g d50) from the tangential speed ut (m/s) at distance
/// y (m) from the bed, by the method of p.shields (turbidity.md §2.4).
Real ShieldsNumber(const SedimentSettings& sed, Real ut, Real y, Real s, Real g, Real nu);

/// Lattice values of the operators (for sediment.lattice_normalisation): the factor-2 upwind
/// settling operator applied to C = z with u_s = (0, -1) (exact: 1), and the HL Laplacian of
/// r^2 (exact: 4), both on the square lattice of the kernel.
struct LatticeFactors {
    Real settling = 1;
    Real laplacian = 4;
};
LatticeFactors ComputeLatticeFactors(const WendlandKernel& k, Real d0);

/// A settling model: computes the settling velocity of every fluid particle and the pair
/// flux vector F_ij of -div(u_s C) ~ -2 sum_j V_j F_ij . grad_i W_ij.
class SettlingModel {
  public:
    virtual ~SettlingModel() = default;
    virtual const char* Name() const = 0;
    virtual SettlingModelKind Kind() const = 0;
    /// u_s of each fluid particle into p.us (and the unhindered u_s0 into us0).
    virtual void Velocities(const StageContext& ctx, ParticleArrays& p,
                            std::vector<Vec2>& us0) const = 0;
};

std::unique_ptr<SettlingModel> MakeSettlingModel(SettlingModelKind kind);
const char* SettlingModelName(SettlingModelKind kind);

/// Everything the sediment stage keeps between calls (scratch only; no state).
struct SedimentWork {
    std::vector<Vec2> us0;             ///< unhindered settling velocity
    std::vector<Real> hind;            ///< C (1 - C)^n (Model-2 flux function / |u_s0|)
    std::vector<Real> pairT;           ///< volume rate into i per list entry
    std::vector<Real> outflow, scale;  ///< limiter
    std::vector<Real> wallT;           ///< net (<= 0) transfer of each fluid particle to the bed
    std::vector<Real> wallPos;         ///< sum of its accepting pair terms (the shares' base)
    std::vector<Real> dVol;            ///< m^2/s, net volume rate into each fluid particle
    std::vector<Real> depRate;         ///< m^2/s, deposition rate into each wall/dummy
    std::vector<Real> pick;            ///< m^2, picked-up volume of each wall particle
    std::vector<Real> sumW;            ///< Shepard denominator of each wall particle
    std::vector<Vec2> acc;             ///< raw / Shepard-averaged acceleration
    std::vector<Real> cOld;
    std::vector<std::int32_t> owner;  ///< wall particle that stores a dummy's deposit
};

/// The whole sediment stage at level n+1 (isph.md §14 step 12): filtered acceleration,
/// settling velocities, settling + diffusion transfers with the limiter, deposition into wall
/// particles, pick-up, and the mixture density rho += (rho_s - rho0) dC.
void AdvanceSediment(const StageContext& ctx, const SettlingModel& model,
                     const LatticeFactors& lattice, const std::vector<Vec2>& uOld, Real dt,
                     ParticleArrays& p, SedimentWork& w);

/// For every dummy particle, the wall particle (same wall) nearest to it; walls map to
/// themselves, everything else to -1.
std::vector<std::int32_t> DepositOwners(const ParticleArrays& p, const NeighbourGrid& grid,
                                        Real radius);

}  // namespace nigori

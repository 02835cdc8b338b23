// The sediment transport stage (turbidity.md §1, §3, §6, §7; paper eqs. 1-7).
//
// Design notes
// - The settling model owns everything model-specific (velocities, pair flux, drag law,
//   whether it reads the filtered acceleration); this stage asks only its interface.
// - Every pair transfer is computed once per list entry from the pair's canonical order
//   (lower index first) and negated for the other side, so the two halves cancel exactly.
// - Settling (factor-2 upwind, §1.3) and diffusion (HL Laplacian, harmonic-mean D, §6.1) are
//   summed per pair before the positivity limiter: a particle whose outflow over the step
//   would exceed its content has all its outgoing transfers scaled down (Kristof), which keeps
//   C >= 0 and conservation.
// - Bed exchange: wall and dummy particles accept settling flux only (boundary-acceptor rule;
//   the wall rule C_j = C_i, u_sj = u_si of the paper); a dummy's share is stored on its wall
//   particle. Pick-up takes at most what was deposited and shares it among the fluid
//   neighbours with Shepard weights (§1.4).
// - All scatters (wall deposits, pick-up) are gathers in index order: results do not depend
//   on the thread count.
#include "core/sediment/transport.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/wall_law.h"

namespace nigori {

Real PickupFlux(Real tauStar, Real tauC, Real cp, Real s, Real g, Real d50, Real nu) {
    if (tauStar <= tauC || tauC <= 0) return 0;
    const Real excess = (tauStar - tauC) / tauC;
    return cp * excess * std::sqrt(excess) * std::pow((s - 1) * g, Real(0.6)) *
           std::pow(d50, Real(0.8)) / std::pow(nu, Real(0.2));
}

Real ShieldsNumber(const SedimentSettings& sed, Real ut, Real y, Real s, Real g, Real nu) {
    const PickupSettings& p = sed.pickup;
    if (p.shields == ShieldsMethod::Fixed) return p.shieldsFixed;
    if (ut <= 0 || y <= 0) return 0;
    const Real viscous2 = nu * ut / y;  // u*^2 of the viscous sublayer
    Real ustar2 = viscous2;
    if (p.shields == ShieldsMethod::LogSmooth) {
        const WallFriction f = SmoothWallFriction(ut, y, nu, p.kappa, p.logE);
        if (f.logLayer) ustar2 = f.uTau * f.uTau;
    } else if (p.shields == ShieldsMethod::LogRough) {
        const Real ks = p.roughness * sed.d50;
        const Real arg = 30 * y / ks;
        if (arg > std::exp(Real(1))) {
            const Real us = p.kappa * ut / std::log(arg);
            ustar2 = us * us;
        }
    }
    return ustar2 / ((s - 1) * g * sed.d50);
}

LatticeFactors ComputeLatticeFactors(const WendlandKernel& k, Real d0) {
    LatticeFactors f;
    const Real re = k.Support();
    const int reach = static_cast<int>(std::ceil(re / d0)) + 1;
    const Real v0 = d0 * d0;
    Real settling = 0, lap = 0;
    for (int a = -reach; a <= reach; ++a) {
        for (int c = -reach; c <= reach; ++c) {
            const Real r = std::hypot(a * d0, c * d0);
            if (r >= re || (a == 0 && c == 0)) continue;
            // Donor above (z_j > 0) carries C_j = z_j; the particle at the origin has C = 0.
            if (c > 0) settling += -2 * v0 * (c * d0) * (c * d0) * k.dWOverR(r);
            lap += Real(0.5) * v0 * k.Khl(r) * r * r;
        }
    }
    f.settling = settling;
    f.laplacian = lap;
    return f;
}

namespace {

inline std::uint8_t T(const ParticleArrays& p, std::int32_t j) {
    return p.type[static_cast<std::size_t>(j)];
}

}  // namespace

std::vector<std::int32_t> DepositOwners(const ParticleArrays& p, const NeighbourGrid& grid,
                                        Real radius) {
    std::vector<std::int32_t> owner(p.Size(), -1);
    std::vector<std::int32_t> near;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (IsWallType(p.type[i])) {
            owner[i] = static_cast<std::int32_t>(i);
        } else if (IsDummyType(p.type[i])) {
            grid.Query(p.x, p.x[i], radius, near);
            Real best = std::numeric_limits<Real>::max();
            for (std::int32_t j : near) {
                if (!IsWallType(T(p, j)) || p.group[static_cast<std::size_t>(j)] != p.group[i])
                    continue;
                const Real d = grid.Periodic()
                                   .Separation(p.x[static_cast<std::size_t>(j)], p.x[i])
                                   .squaredNorm();
                if (d < best) {
                    best = d;
                    owner[i] = j;
                }
            }
        }
    }
    return owner;
}

void AdvanceSediment(const StageContext& ctx, const SettlingModel& model,
                     const LatticeFactors& lattice, const std::vector<Vec2>& uOld, Real dt,
                     ParticleArrays& p, SedimentWork& w) {
    if (model.NeedsFilteredAcceleration()) UpdateFilteredAcceleration(ctx, uOld, dt, p, w);
    AdvanceSedimentClass(ctx, model, lattice, dt, p, w);
}

void UpdateFilteredAcceleration(const StageContext& ctx, const std::vector<Vec2>& uOld, Real dt,
                                ParticleArrays& p, SedimentWork& w) {
    const SimulationSettings& s = ctx.settings;
    const SedimentSettings& sed = s.sediment;
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    const std::int32_t* list = ctx.grid.Data();
    const WendlandKernel& kern = ctx.kernel;
    const Real re = kern.Support();
    const Real g = s.fluid.gravity.norm();
    const auto& x = p.x;

    // 1. Filtered fluid acceleration Du/Dt of the projection (turbidity.md §3.2): raw
    //    (u^{n+1} - u^n)/dt, Shepard average over fluid neighbours, exponential time
    //    filter, clip |a| <= accelClip g. Only a model that reads it updates it (Model-2; a
    //    branch that switches to Model-2 starts from the filter state it finds and relaxes
    //    within a few filter times).
    w.acc.resize(n);
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i)
        w.acc[i] = IsFluidType(type[i]) ? Vec2((p.u[i] - uOld[i]) / dt) : Vec2(Vec2::Zero());
    std::vector<Vec2>& smooth = w.us0;  // reused as scratch before Velocities()
    smooth.resize(n);
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(type[i])) {
            smooth[i].setZero();
            continue;
        }
        if (!sed.accelShepard) {
            smooth[i] = w.acc[i];
            continue;
        }
        Real sw = kern.W(0);
        Vec2 sa = sw * w.acc[i];
        for (auto q = ctx.grid.Begin(i); q < ctx.grid.End(i); ++q) {
            const std::int32_t j = list[q];
            if (!IsFluidType(type[j])) continue;
            const Real r = ctx.Sep(x[j], x[i]).norm();
            if (r >= re) continue;
            const Real wj = kern.W(r);
            sw += wj;
            sa += wj * w.acc[j];
        }
        smooth[i] = sa / sw;
    }
    const Real alpha = sed.accelFilterTime > 0 ? dt / (sed.accelFilterTime + dt) : Real(1);
    const Real clip = sed.accelClip * g;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(type[i])) continue;
        Vec2 a = p.accel[i] + alpha * (smooth[i] - p.accel[i]);
        const Real an = a.norm();
        if (clip >= 0 && an > clip) a *= clip / an;
        p.accel[i] = a;
    }
}

void AdvanceSedimentClass(const StageContext& ctx, const SettlingModel& model,
                          const LatticeFactors& lattice, Real dt, ParticleArrays& p,
                          SedimentWork& w) {
    const SimulationSettings& s = ctx.settings;
    const SedimentSettings& sed = s.sediment;
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    const std::int32_t* list = ctx.grid.Data();
    const WendlandKernel& kern = ctx.kernel;
    const Real re = kern.Support();
    const Real v0 = ctx.d0 * ctx.d0;
    const Real g = s.fluid.gravity.norm();
    const auto& x = p.x;

    // 2. Settling velocities and the per-step state of the model's pair flux; one class of
    //    several moves at u_s0 H_k (the stage's polydisperse hindrance).
    model.Velocities(ctx, p, w.us0);
    if (!w.classHind.empty()) {
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < n; ++i)
            if (IsFluidType(type[i])) p.us[i] = w.us0[i] * w.classHind[i];
    }
    model.PrepareFlux(ctx, p, w);
    const bool settling = model.Settles();

    // 3. Pair transfers (volume rate into i, m^2/s per metre) with the model's flux, and the
    //    limiter's outflow (SettlingPairTransfers, pair_flux_model.h).
    PairTransferSetup setup;
    setup.settling = settling;
    const Real sNorm = sed.latticeNormalisation ? 1 / lattice.settling : Real(1);
    setup.dNorm = sed.latticeNormalisation ? 4 / lattice.laplacian : Real(1);
    setup.pairCoef = -2 * v0 * v0 * sNorm;
    const Real pairCoef = setup.pairCoef;
    model.PairTransfers(ctx, setup, p, w);
    w.scale.assign(n, 1);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(type[i])) continue;
        const Real have = v0 * std::max(p.c[i], Real(0));
        if (dt * w.outflow[i] > have)
            w.scale[i] = w.outflow[i] > 0 ? have / (dt * w.outflow[i]) : 1;
    }
    // 4. Net rates: an outgoing transfer is scaled by its donor's factor.
    w.dVol.assign(n, 0);
    w.depRate.assign(n, 0);
#pragma omp parallel for schedule(dynamic, 256)
    for (std::size_t i = 0; i < n; ++i) {
        const bool fluid = IsFluidType(type[i]);
        const bool bed = IsWallType(type[i]) || IsDummyType(type[i]);
        if (!fluid && !(bed && settling)) continue;
        Real sum = 0;
        for (auto q = ctx.grid.Begin(i); q < ctx.grid.End(i); ++q) {
            const auto j = static_cast<std::size_t>(list[q]);
            if (fluid) {
                const Real t = w.pairT[static_cast<std::size_t>(q)];
                if (t == 0) continue;
                sum += t > 0 ? w.scale[j] * t : w.scale[i] * t;
            } else if (IsFluidType(type[j]) && w.wallT[j] < 0) {
                // This bed particle's share of fluid j's deposition.
                const Real r = ctx.Sep(x[j], x[i]).norm();
                if (r >= re) continue;
                const Vec2 gradJ = kern.dWOverR(r) * ctx.Sep(x[j], x[i]);
                const Real part = std::max(Real(0), -pairCoef * (p.c[j] * p.us[j]).dot(gradJ));
                sum -= w.scale[j] * w.wallT[j] * (part / w.wallPos[j]);
            }
        }
        if (fluid) sum += w.scale[i] * w.wallT[i];
        (fluid ? w.dVol : w.depRate)[i] = sum;
    }
    w.cOld.assign(p.c.begin(), p.c.end());
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i)
        if (IsFluidType(type[i])) p.c[i] += dt * w.dVol[i] / v0;
    if (settling) {
        for (std::size_t i = 0; i < n; ++i) {
            if (w.depRate[i] != 0 && w.owner[i] >= 0)
                p.deposit[static_cast<std::size_t>(w.owner[i])] += dt * w.depRate[i];
        }
    }

    // 5. Pick-up from the deposit (turbidity.md §1.4, §2): Shields number from the Shepard
    //    average of the fluid's tangential speed and wall distance.
    if (sed.pickup.enabled) {
        const Real sRatio = sed.rhoS / s.fluid.rho0;
        const Real nu = s.fluid.nu;
        w.pick.assign(n, 0);
        w.sumW.assign(n, 0);
#pragma omp parallel for schedule(dynamic, 64)
        for (std::size_t b = 0; b < n; ++b) {
            if (!IsWallType(type[b])) continue;
            Real sw = 0, su = 0, sy = 0;
            const Vec2 nb = p.normal[b];
            for (auto q = ctx.grid.Begin(b); q < ctx.grid.End(b); ++q) {
                const auto j = static_cast<std::size_t>(list[q]);
                if (!IsFluidType(type[j])) continue;
                const Real r = ctx.Sep(x[j], x[b]).norm();
                if (r >= re) continue;
                const Real wj = kern.W(r);
                const Vec2 ut = p.u[j] - p.u[j].dot(nb) * nb;
                sw += wj;
                su += wj * ut.norm();
                sy += wj * (ctx.Sep(x[j], x[b]).dot(nb) - Real(0.5) * ctx.d0);
            }
            w.sumW[b] = sw;
            if (sw <= 0) {
                p.shields[b] = 0;
                continue;
            }
            const Real tau =
                ShieldsNumber(sed, su / sw, std::max(sy / sw, Real(0.05) * ctx.d0), sRatio, g, nu);
            p.shields[b] = tau;
            Real ps = PickupFlux(tau, sed.pickup.tauC, sed.pickup.cp, sRatio, g, sed.d50, nu);
            // One class of several: in proportion to its share of the bed.
            if (w.depositTotal != nullptr) {
                const Real all = (*w.depositTotal)[b];
                ps = all > 0 ? ps * (p.deposit[b] / all) : Real(0);
            }
            w.pick[b] = std::min(p.deposit[b], ctx.d0 * ps * dt);  // A_b = d0 per metre
        }
#pragma omp parallel for schedule(dynamic, 64)
        for (std::size_t i = 0; i < n; ++i) {
            if (!IsFluidType(type[i])) continue;
            Real gain = 0;
            for (auto q = ctx.grid.Begin(i); q < ctx.grid.End(i); ++q) {
                const auto b = static_cast<std::size_t>(list[q]);
                if (!IsWallType(type[b]) || w.pick[b] <= 0) continue;
                const Real r = ctx.Sep(x[b], x[i]).norm();
                if (r >= re) continue;
                gain += w.pick[b] * kern.W(r) / w.sumW[b];
            }
            if (gain > 0) p.c[i] += gain / v0;
        }
        for (std::size_t b = 0; b < n; ++b)
            if (w.pick[b] > 0) p.deposit[b] -= w.pick[b];
    }

    // 6. Mixture density follows C (particle volume fixed, turbidity.md §6.1).
    const Real drho = sed.rhoS - s.fluid.rho0;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i)
        if (IsFluidType(type[i])) p.rho[i] += drho * (p.c[i] - w.cOld[i]);
}

}  // namespace nigori

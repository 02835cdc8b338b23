// The sediment stage (turbidity.md §1, §3, §6, §7; paper eqs. 1-7).
//
// Design notes
// - Every pair transfer is computed once per list entry from the pair's canonical order
//   (lower index first) and negated for the other side, so the two halves cancel exactly.
// - Settling (factor-2 upwind, §1.3) and diffusion (HL Laplacian, harmonic-mean D, §6.1) are
//   summed per pair before the positivity limiter: a particle whose outflow over the step
//   would exceed its content has all its outgoing transfers scaled down (Kristof), which keeps
//   C >= 0 and conservation.
// - Bed exchange: wall and dummy particles accept settling flux only (boundary-acceptor rule;
//   for Model-2 the wall rule C_j = C_i, u_sj = u_si of the paper); a dummy's share is stored
//   on its wall particle. Pick-up takes at most what was deposited and shares it among the
//   fluid neighbours with Shepard weights (§1.4).
// - All scatters (wall deposits, pick-up) are gathers in index order: results do not depend
//   on the thread count.
#include "sediment.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace nigori {

Real SettlingSpeed(Real d50, Real rhoS, Real rhoL, Real nu, Real G, DragLaw law) {
    const Real stokes = d50 * d50 * (rhoS - rhoL) * G / (18 * rhoL * nu);
    if (stokes <= 0 || law == DragLaw::Stokes || law == DragLaw::Auto) return stokes;
    const Real a = Real(0.15) * d50 / nu;  // Re_p = w d / nu = (a / 0.15) w
    if (law == DragLaw::Linear) {
        // w (1 + a w) = w_St: the positive root, in the cancellation-free form.
        return 2 * stokes / (1 + std::sqrt(1 + 4 * a * stokes));
    }
    // Schiller-Naumann: Newton on g(w) = w (1 + 0.15 Re^0.687) - w_St from the linear root.
    Real w = 2 * stokes / (1 + std::sqrt(1 + 4 * a * stokes));
    for (int it = 0; it < 20; ++it) {
        const Real re = w * d50 / nu;
        const Real p = std::pow(re, Real(0.687));
        const Real g = w * (1 + Real(0.15) * p) - stokes;
        const Real dg = 1 + Real(0.15) * Real(1.687) * p;
        const Real step = g / dg;
        w -= step;
        if (std::abs(step) <= Real(1e-14) * w) break;
    }
    return w;
}

DragLaw EffectiveDrag(const SedimentSettings& s, SettlingModelKind model) {
    if (s.drag != DragLaw::Auto) return s.drag;
    return model == SettlingModelKind::Model2 ? DragLaw::Linear : DragLaw::Stokes;
}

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
        Real us = std::sqrt(viscous2);
        if (y * us / nu >= 11) {
            for (int it = 0; it < 30; ++it) {
                const Real next = p.kappa * ut / std::log(p.logE * y * us / nu);
                const bool done = std::abs(next - us) <= Real(1e-12) * us;
                us = next;
                if (done) break;
            }
            if (y * us / nu >= 11) ustar2 = us * us;
        }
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

const char* SettlingModelName(SettlingModelKind kind) {
    switch (kind) {
        case SettlingModelKind::Model1:
            return "model_1";
        case SettlingModelKind::Model2:
            return "model_2";
        default:
            return "none";
    }
}

namespace {

class NoSettling final : public SettlingModel {
  public:
    const char* Name() const override { return "none"; }
    SettlingModelKind Kind() const override { return SettlingModelKind::None; }
    void Velocities(const StageContext&, ParticleArrays& p, std::vector<Vec2>& us0) const override {
        std::fill(p.us.begin(), p.us.end(), Vec2::Zero());
        us0.assign(p.Size(), Vec2::Zero());
    }
};

/// Model-1: the constant settling velocity w along g (Stokes, or a drag law), paper eq. 3.
class Model1 final : public SettlingModel {
  public:
    const char* Name() const override { return "model_1"; }
    SettlingModelKind Kind() const override { return SettlingModelKind::Model1; }
    void Velocities(const StageContext& ctx, ParticleArrays& p,
                    std::vector<Vec2>& us0) const override {
        const SimulationSettings& s = ctx.settings;
        const Vec2 g = s.fluid.gravity;
        const Real gn = g.norm();
        const Real w = SettlingSpeed(s.sediment.d50, s.sediment.rhoS, s.fluid.rho0, s.fluid.nu, gn,
                                     EffectiveDrag(s.sediment, Kind()));
        const Vec2 us = gn > 0 ? Vec2(w * g / gn) : Vec2(Vec2::Zero());
        us0.resize(p.Size());
        for (std::size_t i = 0; i < p.Size(); ++i) {
            const bool f = IsFluidType(p.type[i]);
            p.us[i] = f ? us : Vec2(Vec2::Zero());
            us0[i] = p.us[i];
        }
    }
};

/// Model-2: u_s0 = -d^2 (rho_s - rho_l) / (18 mu f(Re_p)) (Du/Dt - g) (eq. 4) with the filtered
/// acceleration, hindered by (1 - C)^n (eq. 5).
class Model2 final : public SettlingModel {
  public:
    const char* Name() const override { return "model_2"; }
    SettlingModelKind Kind() const override { return SettlingModelKind::Model2; }
    void Velocities(const StageContext& ctx, ParticleArrays& p,
                    std::vector<Vec2>& us0) const override {
        const SimulationSettings& s = ctx.settings;
        const SedimentSettings& sed = s.sediment;
        const DragLaw law = EffectiveDrag(sed, Kind());
        const Vec2 g = s.fluid.gravity;
        us0.resize(p.Size());
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < p.Size(); ++i) {
            if (!IsFluidType(p.type[i])) {
                p.us[i].setZero();
                us0[i].setZero();
                continue;
            }
            const Vec2 drive = p.accel[i] - g;  // Du/Dt - g
            const Real G = drive.norm();
            if (G <= 0) {
                p.us[i].setZero();
                us0[i].setZero();
                continue;
            }
            const Real w = SettlingSpeed(sed.d50, sed.rhoS, s.fluid.rho0, s.fluid.nu, G, law);
            us0[i] = -w / G * drive;
            const Real c = std::clamp(p.c[i], Real(0), Real(1));
            p.us[i] = us0[i] * std::pow(1 - c, sed.hinderedExponent);
        }
    }
};

inline std::uint8_t T(const ParticleArrays& p, std::int32_t j) {
    return p.type[static_cast<std::size_t>(j)];
}

}  // namespace

std::unique_ptr<SettlingModel> MakeSettlingModel(SettlingModelKind kind) {
    switch (kind) {
        case SettlingModelKind::Model1:
            return std::make_unique<Model1>();
        case SettlingModelKind::Model2:
            return std::make_unique<Model2>();
        default:
            return std::make_unique<NoSettling>();
    }
}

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
                const Real d = (p.x[static_cast<std::size_t>(j)] - p.x[i]).squaredNorm();
                if (d < best) {
                    best = d;
                    owner[i] = j;
                }
            }
        }
    }
    return owner;
}

namespace {

/// Godunov flux of f = |w| h(C) from the upstream state (Cu, hu) to the downstream (Cd, hd),
/// h(C) = C (1 - C)^n with its maximum hp at Cp = 1/(n+1) (turbidity.md §1.3 caveat).
inline Real GodunovH(Real cu, Real hu, Real cd, Real hd, Real cp, Real hp) {
    if (cu <= cd) return std::min(hu, hd);
    if (cd <= cp && cp <= cu) return hp;
    return std::max(hu, hd);
}

}  // namespace

void AdvanceSediment(const StageContext& ctx, const SettlingModel& model,
                     const LatticeFactors& lattice, const std::vector<Vec2>& uOld, Real dt,
                     ParticleArrays& p, SedimentWork& w) {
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

    // 1. Filtered fluid acceleration Du/Dt of the projection (turbidity.md §3.2): raw
    //    (u^{n+1} - u^n)/dt, Shepard average over fluid neighbours, exponential time
    //    filter, clip |a| <= accelClip g. Only Model-2 reads it (a branch that switches to
    //    Model-2 starts from the filter state it finds and relaxes within a few filter times).
    if (model.Kind() == SettlingModelKind::Model2) {
        w.acc.resize(n);
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < n; ++i)
            w.acc[i] = IsFluidType(type[i]) ? Vec2((p.u[i] - uOld[i]) / dt) : Vec2(Vec2::Zero());
        {
            std::vector<Vec2>& smooth = w.us0;  // reused as scratch before Velocities()
            smooth.resize(n);
#pragma omp parallel for schedule(static)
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
                    const Real r = (x[j] - x[i]).norm();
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
    }

    // 2. Settling velocities.
    model.Velocities(ctx, p, w.us0);
    const SettlingModelKind kind = model.Kind();
    const bool settling = kind != SettlingModelKind::None;
    const Real nh = sed.hinderedExponent;
    const Real cpk = 1 / (nh + 1), hp = cpk * std::pow(1 - cpk, nh);
    if (kind == SettlingModelKind::Model2) {
        w.hind.resize(n);
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < n; ++i) {
            const Real c = std::clamp(p.c[i], Real(0), Real(1));
            w.hind[i] = c * std::pow(1 - c, nh);
        }
    }
    const Real sNorm = sed.latticeNormalisation ? 1 / lattice.settling : Real(1);
    const Real dNorm = sed.latticeNormalisation ? 4 / lattice.laplacian : Real(1);
    const Real sigmaK = s.turbulence.sigmaK;
    const bool godunov = sed.flux == SettlingFlux::Godunov;
    const Real cMax = sed.cMax;

    // Pair flux vector F_ab (a < b) of the settling term, in the canonical order.
    auto pairFlux = [&](std::size_t a, std::size_t b) -> Vec2 {
        const Vec2 xab = x[a] - x[b];
        if (kind == SettlingModelKind::Model1) {
            const Vec2 ubar = Real(0.5) * (p.us[a] + p.us[b]);
            // Kristof's branch (eq. 3): b lies up-settling of a -> b donates.
            return ubar.dot(xab) > 0 ? Vec2(p.c[b] * ubar) : Vec2(p.c[a] * ubar);
        }
        // Model-2: per component (eq. 6), Godunov flux of w0_k C (1 - C)^n.
        const Vec2 u0 = Real(0.5) * (w.us0[a] + w.us0[b]);
        Vec2 f;
        for (int k = 0; k < 2; ++k) {
            const Real uk = u0[k];
            const bool bUp = uk * xab[k] > 0;  // b upstream along component k
            const std::size_t up = bUp ? b : a, dn = bUp ? a : b;
            const Real h =
                godunov ? GodunovH(p.c[up], w.hind[up], p.c[dn], w.hind[dn], cpk, hp) : w.hind[up];
            f[k] = uk * h;
        }
        return f;
    };
    // D_i = nu_t / sigma_k + background (m^2/s).
    auto diff = [&](std::size_t i) { return p.nut[i] / sigmaK + sed.diffusivity; };

    // 3. Pair transfers (volume rate into i, m^2/s per metre) and the limiter's outflow.
    //    Against the bed the fluid particle's transfer is the net over its wall and dummy
    //    neighbours, -2 V0^2 C_i u_si . sum_b grad_i W_ib (the wall rule C_b = C_i,
    //    u_sb = u_si), kept only if it leaves the fluid: a side wall (u_s along it) then
    //    takes nothing, a lid gives nothing. It is shared among the bed particles in
    //    proportion to their accepting pair terms.
    w.pairT.resize(ctx.grid.TotalPairs());
    w.outflow.assign(n, 0);
    w.wallT.assign(n, 0);
    w.wallPos.assign(n, 0);
    const Real pairCoef = -2 * v0 * v0 * sNorm;
#pragma omp parallel for schedule(dynamic, 256)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(type[i])) continue;
        Real out = 0, pos = 0;
        Vec2 gsum = Vec2::Zero();
        const Vec2 fi = p.c[i] * p.us[i];
        for (auto q = ctx.grid.Begin(i); q < ctx.grid.End(i); ++q) {
            const auto j = static_cast<std::size_t>(list[q]);
            Real t = 0;
            const Real r = (x[j] - x[i]).norm();
            if (r < re) {
                if (IsFluidType(type[j])) {
                    const std::size_t a = std::min(i, j), b = std::max(i, j);
                    Real ta = 0;  // into a
                    if (settling) {
                        const Vec2 gradA = kern.dWOverR(r) * (x[a] - x[b]);
                        ta = pairCoef * pairFlux(a, b).dot(gradA);
                        // Acceptance blocked at saturation.
                        if ((ta > 0 && p.c[a] >= cMax) || (ta < 0 && p.c[b] >= cMax)) ta = 0;
                    }
                    const Real da = diff(a), db = diff(b);
                    if (da + db > 0) {
                        const Real dab = 2 * da * db / (da + db);
                        ta += v0 * dNorm * Real(0.5) * v0 * kern.Khl(r) * dab * (p.c[b] - p.c[a]);
                    }
                    t = i == a ? ta : -ta;
                } else if (settling && (IsWallType(type[j]) || IsDummyType(type[j]))) {
                    const Vec2 gradI = kern.dWOverR(r) * (x[i] - x[j]);
                    gsum += gradI;
                    pos += std::max(Real(0), -pairCoef * fi.dot(gradI));
                }
            }
            w.pairT[static_cast<std::size_t>(q)] = t;
            if (t < 0) out -= t;
        }
        const Real tw = std::min(Real(0), pairCoef * fi.dot(gsum));
        w.wallT[i] = pos > 0 ? tw : Real(0);
        w.wallPos[i] = pos;
        w.outflow[i] = out - w.wallT[i];
    }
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
                const Real r = (x[j] - x[i]).norm();
                if (r >= re) continue;
                const Vec2 gradJ = kern.dWOverR(r) * (x[j] - x[i]);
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
#pragma omp parallel for schedule(static)
        for (std::size_t b = 0; b < n; ++b) {
            if (!IsWallType(type[b])) continue;
            Real sw = 0, su = 0, sy = 0;
            const Vec2 nb = p.normal[b];
            for (auto q = ctx.grid.Begin(b); q < ctx.grid.End(b); ++q) {
                const auto j = static_cast<std::size_t>(list[q]);
                if (!IsFluidType(type[j])) continue;
                const Real r = (x[j] - x[b]).norm();
                if (r >= re) continue;
                const Real wj = kern.W(r);
                const Vec2 ut = p.u[j] - p.u[j].dot(nb) * nb;
                sw += wj;
                su += wj * ut.norm();
                sy += wj * ((x[j] - x[b]).dot(nb) - Real(0.5) * ctx.d0);
            }
            w.sumW[b] = sw;
            if (sw <= 0) {
                p.shields[b] = 0;
                continue;
            }
            const Real tau =
                ShieldsNumber(sed, su / sw, std::max(sy / sw, Real(0.05) * ctx.d0), sRatio, g, nu);
            p.shields[b] = tau;
            const Real ps = PickupFlux(tau, sed.pickup.tauC, sed.pickup.cp, sRatio, g, sed.d50, nu);
            w.pick[b] = std::min(p.deposit[b], ctx.d0 * ps * dt);  // A_b = d0 per metre
        }
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < n; ++i) {
            if (!IsFluidType(type[i])) continue;
            Real gain = 0;
            for (auto q = ctx.grid.Begin(i); q < ctx.grid.End(i); ++q) {
                const auto b = static_cast<std::size_t>(list[q]);
                if (!IsWallType(type[b]) || w.pick[b] <= 0) continue;
                const Real r = (x[b] - x[i]).norm();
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

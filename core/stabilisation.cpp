#include "stabilisation.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "geometry.h"
#include "sediment/grain_classes.h"
#include "sph_operators.h"
#include "time_step.h"

namespace nigori {

void NearSurface(const StageContext& ctx, const ParticleArrays& p, int rings,
                 std::vector<std::uint8_t>& mark, std::vector<std::uint8_t>& next) {
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    const NeighbourGrid& grid = ctx.grid;
    const std::int32_t* list = grid.Data();
    const Real re = ctx.kernel.Support();
    const auto& x = p.x;
    mark.assign(n, 0);
    next.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) mark[i] = IsFluidType(type[i]) && p.surface[i];
    for (int ring = 0; ring < rings; ++ring) {
#pragma omp parallel for schedule(dynamic, 64)
        for (std::size_t i = 0; i < n; ++i) {
            next[i] = mark[i];
            if (!IsFluidType(type[i]) || mark[i]) continue;
            for (auto k = grid.Begin(i); k < grid.End(i) && !next[i]; ++k) {
                const std::int32_t j = list[k];
                if (mark[j] && ctx.Sep(x[j], x[i]).norm() < re) next[i] = 1;
            }
        }
        mark.swap(next);
    }
}

void Stabilisation::Apply(const StageContext& ctx, const DomainBox& domain,
                          const std::vector<Vec2>& xPre, ParticleArrays& p, Real dt,
                          const std::function<void(StabilisationPart)>& after) {
    const auto done = [&](StabilisationPart part) {
        if (after) after(part);
    };
    if (ctx.settings.scheme.ds) {
        Stabilise(ctx, xPre, p, dt);
        done(StabilisationPart::Ds);
    }
    if (ctx.settings.scheme.shifting) {
        Shift(ctx, p, dt);
        done(StabilisationPart::Shifting);
    }
    GuardWalls(ctx, domain, p);
    done(StabilisationPart::WallGuard);
}

/// With ds_zone = free_surface only particles within two kernel supports of a free-surface
/// particle are kicked (the free surface is where the scheme needs DS to stay stable;
/// shifting can then regularise the interior); with boundaries (the default) also those within
/// one kernel support of a wall particle.
void Stabilisation::Stabilise(const StageContext& ctx, const std::vector<Vec2>& xPre,
                              ParticleArrays& p, Real dt) {
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    const NeighbourGrid& grid = ctx.grid;
    const std::int32_t* list = grid.Data();
    const Real dds = ctx.settings.scheme.dsThreshold * ctx.d0;
    const Real tau =
        FeedbackTimeScale(ctx.settings, ctx.settings.scheme.dsTime, ctx.d0, dt, ctx.speed);
    const Real cds = ctx.settings.scheme.dsCoefficient;
    const Real coef = ctx.settings.scheme.dsTime == FeedbackTime::Step ? cds / (2 * dt)
                                                                       : cds * dt / (2 * tau * tau);
    auto& x = p.x;
    du.assign(n, Vec2::Zero());
    const DsZone where = ctx.settings.scheme.dsZone;
    const bool zoned = where != DsZone::Everywhere;
    if (zoned) NearSurface(ctx, p, 2, zone, zoneNext);
    // With boundaries a particle outside the surface zone is kicked if a wall particle lies
    // within a kernel support: found in the same walk as its close pairs.
    const bool byWall = where == DsZone::Boundaries;
    const Real re2 = ctx.kernel.Support() * ctx.kernel.Support();
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(type[i])) continue;
        bool kicked = !zoned || zone[i];
        if (!kicked && !byWall) continue;
        Vec2 acc = Vec2::Zero();
        for (auto k = grid.Begin(i); k < grid.End(i); ++k) {
            const std::int32_t j = list[k];
            if (!IsSolvedType(type[j]) && !IsInflowType(type[j])) continue;
            const Vec2 rji = ctx.Sep(x[j], x[i]);
            const Real r2 = rji.squaredNorm();
            if (!kicked && IsWallType(type[j]) && r2 < re2) kicked = true;
            if (r2 >= dds * dds) continue;
            Vec2 e = ctx.Sep(xPre[j], xPre[i]);
            const Real el = e.norm();
            if (el <= 0) continue;
            e /= el;
            const Real rpar = rji.dot(e);
            const Real rperp2 = std::max(Real(0), r2 - rpar * rpar);
            const Real delta = std::sqrt(std::max(Real(0), dds * dds - rperp2)) - rpar;
            if (delta <= 0) continue;
            acc -= delta * e;
        }
        if (kicked) du[i] = coef * acc;
    }
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(type[i])) continue;
        p.u[i] += du[i];
        x[i] += dt * du[i];
    }
}

/// Fickian particle shifting (Lind et al. 2012): dr_i = -D grad C_i with the tensile factor
/// of ShiftingGradientAt over all non-retired neighbours (walls and dummies keep fluid out of
/// the wall), D = A h U dt (U: scheme.shifting_speed, by default the fluid's max |u|, Xu et
/// al. 2009), |dr| <= shifting_max d0. Particles flagged free-surface are not shifted
/// (scheme.shifting_surface = fixed) or, like their fluid neighbours, keep only the part
/// tangential to the surface, with the normal -sum_j W_ij grad C_j / |...| (smoothed over the fluid
/// neighbours so that a tangential irregularity does not tilt it). The velocity follows to first
/// order, u_i += (dr . grad) u_i with the GC gradient, or stays the particle's
/// (scheme.shifting_velocity). Where the density interface is sharp (|grad
/// rho| h > shifting_interface_threshold rho0) the part along grad rho is removed too
/// (scheme.shifting_interface). C is Taylor-corrected the same way (within the range of its
/// neighbours, the corrections rescaled to sum to zero, so the sediment total is exact) and rho
/// follows it (scheme.shifting_concentration).
namespace {

/// Whether f has one value over the fluid particles (serial: exact).
bool UniformOverFluid(const ParticleArrays& p, const std::vector<Real>& f) {
    bool first = true;
    Real v = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (!IsFluidType(p.type[i])) continue;
        if (first)
            v = f[i], first = false;
        else if (f[i] != v)
            return false;
    }
    return true;
}

/// Whether f is zero at every fluid particle.
bool ZeroOverFluid(const ParticleArrays& p, const std::vector<Real>& f) {
    for (std::size_t i = 0; i < p.Size(); ++i)
        if (IsFluidType(p.type[i]) && f[i] != 0) return false;
    return true;
}

}  // namespace

void Stabilisation::Shift(const StageContext& ctx, ParticleArrays& p, Real dt) {
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    const NeighbourGrid& grid = ctx.grid;
    const std::int32_t* list = grid.Data();
    const WendlandKernel& kernel = ctx.kernel;
    const Real d0 = ctx.d0;
    const Real v0 = d0 * d0, re = kernel.Support();
    const Real detLimit = Real(0.1) * ctx.detM0;
    const Real a = ctx.settings.scheme.shiftingCoefficient * kernel.H() * dt;
    const Real cap = ctx.settings.scheme.shiftingMax * d0;
    auto& x = p.x;
    auto& u = p.u;
    const SchemeSettings& scheme = ctx.settings.scheme;
    // Where every fluid particle has the same density (the interface rule's gradient is then
    // exactly zero) or every concentration is zero (the Taylor correction is then exactly
    // zero), those neighbour walks are skipped: the same bits, a third of the stage's cost
    // in a flow of clear water.
    const bool layered = !UniformOverFluid(p, p.rho);
    const bool interfaceTangential =
        scheme.shiftingInterface == ShiftingInterface::Tangential && layered;
    const Real sharp = scheme.shiftingInterfaceThreshold * ctx.settings.fluid.rho0;
    const std::size_t K = p.Classes();  // grain-size classes: each C corrected on its own
    bool anyC = false;
    if (K == 0) anyC = !ZeroOverFluid(p, p.c);
    for (std::size_t k = 0; k < K && !anyC; ++k) anyC = !ZeroOverFluid(p, p.cClass[k]);
    const bool taylorC = scheme.shiftingConcentration == ShiftingConcentration::Taylor && anyC;
    const bool fixedSurface = scheme.shiftingSurface == ShiftingSurface::Fixed;
    const bool taylorU = scheme.shiftingVelocity != ShiftingVelocity::Carried;
    // ShiftingVelocity::InterfacesCarried: where the density varies (never in a fluid of one
    // density, which then keeps the Taylor correction's bits).
    const bool carryAtInterfaces =
        scheme.shiftingVelocity == ShiftingVelocity::InterfacesCarried && layered;
    // The plain grad rho over fluid neighbours (both interface rules) and whether a wall
    // particle lies within a kernel support (carryAtInterfaces), from the first walk.
    const bool needRho = interfaceTangential || carryAtInterfaces;
    const Real drho = ctx.settings.sediment.rhoS - ctx.settings.fluid.rho0;
    NearSurface(ctx, p, 1, zone, zoneNext);
    const std::vector<std::uint8_t>& near = zone;
    Real uMax = 0;  // scheme.shifting_speed = "max" (serial: any thread count gives the same)
    if (scheme.shiftingSpeed == ShiftingSpeed::Max) {
        for (std::size_t i = 0; i < n; ++i)
            if (IsFluidType(type[i])) uMax = std::max(uMax, u[i].squaredNorm());
        uMax = std::sqrt(uMax);
    }
    const bool localSpeed = scheme.shiftingSpeed == ShiftingSpeed::Local;
    const bool strainSpeed = scheme.shiftingSpeed == ShiftingSpeed::Strain;
    gradShift.assign(n, Vec2::Zero());
    gradC.assign(n, Vec2::Zero());
    dr.assign(n, Vec2::Zero());
    du.assign(n, Vec2::Zero());
    if (taylorC) {
        dc.assign(n, 0);
        dcClass.resize(K);
        for (auto& d : dcClass) d.assign(n, 0);
    }
    const auto present = [&](std::int32_t j) {
        return type[j] != static_cast<std::uint8_t>(ParticleType::Retired);
    };
    const auto use = [&](std::int32_t j) { return IsSolvedType(type[j]) || IsInflowType(type[j]); };
    // Lind's gradients and the velocity gradient of the Taylor correction in one walk (the
    // velocity's neighbours, solved and inflow particles, are among the present ones).
    gradUx.resize(n);
    gradUy.resize(n);
    if (needRho) {
        gradRho.assign(n, Vec2::Zero());
        wallNear.assign(n, 0);
    }
    const Real* rho = p.rho.data();
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(type[i])) continue;
        VectorGradientSum gu;
        Vec2 gr = Vec2::Zero();
        bool wall = false;
        const ShiftingGradients g = ShiftingGradientAt(
            kernel, v0, d0, grid.View(x), i, list + grid.Begin(i), list + grid.End(i), present,
            [&](std::int32_t j, const Vec2& rji, Real r) {
                if (use(j)) gu.Add(kernel, v0, u.data(), i, j, rji, r);
                if (!needRho) return;
                // GradientAt's plain sum, term for term (the same bits).
                if (IsFluidType(type[j])) gr -= v0 * (rho[j] - rho[i]) * kernel.dWOverR(r) * rji;
                wall = wall || IsWallType(type[j]);
            });
        gradShift[i] = g.tensile;
        gradC[i] = g.plain;
        std::tie(gradUx[i], gradUy[i]) = gu.Result(true, detLimit);
        if (needRho) {
            gradRho[i] = gr;
            wallNear[i] = wall;
        }
    }
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(type[i]) || (fixedSurface && p.surface[i])) continue;
        const bool nearSurface = near[i] != 0;
        Vec2 nsum = kernel.W(0) * gradC[i];
        for (auto k = grid.Begin(i); k < grid.End(i) && nearSurface; ++k) {
            const std::int32_t j = list[k];
            if (!IsFluidType(type[j])) continue;
            const Real r = ctx.Sep(x[j], x[i]).norm();
            if (r < re) nsum += kernel.W(r) * gradC[j];
        }
        Real speed = uMax;
        if (localSpeed) {
            speed = u[i].norm();
        } else if (strainSpeed) {
            // |S| = sqrt(2 S : S), S = (grad u + grad u^T) / 2.
            const Real sxx = gradUx[i].x(), syy = gradUy[i].y();
            const Real sxy = Real(0.5) * (gradUx[i].y() + gradUy[i].x());
            speed = kernel.H() * std::sqrt(2 * (sxx * sxx + syy * syy + 2 * sxy * sxy));
        }
        const Real diffusion = a * speed;
        Vec2 d = Vec2::Zero();
        if (!nearSurface) {
            d = ShiftDisplacement(gradShift[i], diffusion, cap);
        } else if (nsum.norm() > 0) {
            const Vec2 normal = -nsum.normalized();
            d = ShiftDisplacement(gradShift[i], diffusion, cap, &normal);
        }
        if (d.isZero(0)) continue;
        const auto fluid = [&](std::int32_t j) { return IsFluidType(type[j]); };
        const bool sharpHere = needRho && gradRho[i].norm() * kernel.H() > sharp;
        if (interfaceTangential && sharpHere) {
            // A sharp density interface keeps its particles on their side, as a free surface
            // does: no shift along grad rho (density_currents.md §4).
            const Vec2 e = gradRho[i].normalized();
            d -= d.dot(e) * e;
        }
        dr[i] = d;
        // With interfaces_carried, where the density varies away from the free surface and
        // the walls the particle carries its u, as it carries its C.
        const bool carried = carryAtInterfaces && sharpHere && !nearSurface && !wallNear[i];
        if (taylorU && !carried) du[i] = Vec2(gradUx[i].dot(d), gradUy[i].dot(d));
        if (taylorC) {
            // C at the new position to first order, kept within the neighbourhood's range.
            const auto taylor = [&](const std::vector<Real>& c) {
                const Vec2 gc =
                    GradientAt(kernel, v0, grid.View(x), c.data(), i, list + grid.Begin(i),
                               list + grid.End(i), fluid, true, detLimit);
                Real lo = c[i], hi = c[i];
                for (auto k = grid.Begin(i); k < grid.End(i); ++k) {
                    const std::int32_t j = list[k];
                    if (!IsFluidType(type[j]) || ctx.Sep(x[j], x[i]).norm() >= re) continue;
                    lo = std::min(lo, c[j]);
                    hi = std::max(hi, c[j]);
                }
                return std::clamp(c[i] + gc.dot(d), lo, hi) - c[i];
            };
            if (K == 0) dc[i] = taylor(p.c);
            for (std::size_t k = 0; k < K; ++k) dcClass[k][i] = taylor(p.cClass[k]);
        }
    }
    if (taylorC) {
        KeepSedimentTotal(p, dc);
        for (auto& d : dcClass) KeepSedimentTotal(p, d);
    }
    if (taylorC && K > 0) {
        // rho follows each class with its own grain density; C is the classes' sum.
        const std::vector<GrainClass> classes = GrainClasses(ctx.settings.sediment);
        for (std::size_t k = 0; k < K; ++k) {
            const Real drhoK = classes[k].rhoS - ctx.settings.fluid.rho0;
#pragma omp parallel for schedule(static)
            for (std::size_t i = 0; i < n; ++i) {
                if (!IsFluidType(type[i]) || dcClass[k][i] == 0) continue;
                p.cClass[k][i] += dcClass[k][i];
                p.rho[i] += drhoK * dcClass[k][i];
            }
        }
        p.SumClasses();
    }
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(type[i])) continue;
        x[i] += dr[i];
        u[i] += du[i];
        if (taylorC && dc[i] != 0) {
            p.c[i] += dc[i];
            p.rho[i] += drho * dc[i];
        }
    }
}

/// Scale the C corrections so that they sum to zero: with a net gain E = P - N (P, N the sums
/// of the positive and negative parts) the positive parts are scaled by 1 - E/P, with a net
/// loss the negative parts by 1 + E/N. Each correction keeps its sign and shrinks, so C stays
/// within its neighbourhood's range. Sums in index order (any thread count gives the same).
void Stabilisation::KeepSedimentTotal(const ParticleArrays& p, std::vector<Real>& dc) {
    Real pos = 0, neg = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (!IsFluidType(p.type[i])) continue;
        if (dc[i] > 0) pos += dc[i];
        if (dc[i] < 0) neg -= dc[i];
    }
    const Real net = pos - neg;
    if (net == 0) return;
    const bool shrinkGain = net > 0;
    const Real scale = shrinkGain ? 1 - net / pos : 1 + net / neg;
    for (std::size_t i = 0; i < p.Size(); ++i)
        if ((shrinkGain && dc[i] > 0) || (!shrinkGain && dc[i] < 0)) dc[i] *= scale;
}

void Stabilisation::GuardWalls(const StageContext& ctx, const DomainBox& domain,
                               ParticleArrays& p) {
    const std::size_t n = p.Size();
    const Real d0 = ctx.d0;
    auto& x = p.x;
    auto& u = p.u;
    const auto& walls = ctx.settings.walls;
    const Real band = (DummyLayers(ctx.kernel.Support(), d0) + 1) * d0;
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(p.type[i])) continue;
        for (const WallPolyline& w : walls) {
            Vec2 q, nrm;
            bool beyondEnd = false;
            NearestOnWall(w, x[i], q, nrm, &beyondEnd);
            // Past an open end (under a lifting gate, over a wall's top) no side is solid.
            if (beyondEnd) continue;
            const Vec2 dq = x[i] - q;
            const Real dist = dq.norm();
            if (dist > band || dq.dot(nrm) >= 0) continue;
            x[i] = q + Real(0.25) * d0 * nrm;
            const Real un = u[i].dot(nrm);
            if (un < 0) u[i] -= un * nrm;
        }
        // An inlet's segment is a wall to fluid pushed back through it (into its buffer).
        for (const InletSettings& in : ctx.settings.inlets) {
            const Vec2 e = in.b - in.a, nrm = in.Normal();
            const Real along = (x[i] - in.a).dot(e), left = (x[i] - in.a).dot(nrm);
            if (along < 0 || along > e.squaredNorm() || left >= 0 || left < -band) continue;
            x[i] += (Real(0.25) * d0 - left) * nrm;
            const Real un = u[i].dot(nrm);
            if (un < 0) u[i] -= un * nrm;
        }
        bool out = !domain.Contains(x[i]);
        for (const OutletSettings& o : ctx.settings.outlets) out = out || o.Passed(x[i], 2 * d0);
        if (out) {
            p.type[i] = static_cast<std::uint8_t>(ParticleType::Retired);
            u[i].setZero();
            p.p[i] = 0;
        }
    }
}

}  // namespace nigori

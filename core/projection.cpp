// Projection, first and last part (isph.md §14 steps 3-5, 9): level-n density and rate,
// prediction, wall density, free surface, velocity correction. The PPE is in
// projection_ppe.cpp.
#include "projection.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "neighbours.h"
#include "pressure_solver.h"
#include "sph_operators.h"

namespace nigori {
namespace {

/// m/s^2, the Morris pair sum of particle i's viscous stress, sum_j V0 a b (r_ij . grad W) /
/// (r^2 + eta^2) (u_i - u_j) with eta^2 = 0.01 h^2, over the neighbours j within the support
/// for which factors(j, a, b) sets the pair's factors a, b (m^2/s between them) and returns
/// true. Shared by the eddy stress and the interface viscosity.
template <class Factors>
Vec2 MorrisSum(const StageContext& ctx, const std::vector<Vec2>& x, const std::vector<Vec2>& u,
               std::size_t i, Factors factors) {
    const WendlandKernel& kernel = ctx.kernel;
    const Real v0 = ctx.d0 * ctx.d0, re = kernel.Support();
    const Real eta2 = Real(0.01) * kernel.H() * kernel.H();
    const std::int32_t* list = ctx.grid.Data();
    Vec2 acc = Vec2::Zero();
    for (auto k = ctx.grid.Begin(i); k < ctx.grid.End(i); ++k) {
        const std::int32_t j = list[k];
        Real a = 0, b = 0;
        if (!factors(j, a, b)) continue;
        const Real r = ctx.Sep(x[i], x[j]).norm();
        if (r >= re || r == 0) continue;
        acc += v0 * a * b * kernel.dWOverR(r) * r * r / (r * r + eta2) * (u[i] - u[j]);
    }
    return acc;
}

/// Whether values[i] is one value for every particle i that counts(type[i]) (true for none).
template <class Counts>
bool OneValue(const std::vector<std::uint8_t>& type, const std::vector<Real>& values,
              Counts counts) {
    const Real* first = nullptr;
    for (std::size_t i = 0; i < type.size(); ++i) {
        if (!counts(type[i])) continue;
        if (!first) first = &values[i];
        if (values[i] != *first) return false;
    }
    return true;
}

}  // namespace

Projection::Projection() : solver(std::make_unique<PressureSolver>()) {}
Projection::~Projection() = default;

void Projection::MeasureLevelN(const StageContext& ctx, ParticleArrays& p) {
    rateN.resize(p.Size());
    ComputeNumberDensityAndRate(ctx.kernel, ctx.grid, p, p.x, p.u, p.n, rateN,
                                ctx.settings.pressure.wall == WallPressure::Extrapolated);
}

void Projection::Predict(const StageContext& ctx, const LatticeReference& lat, ParticleArrays& p,
                         Real dt, bool turbulent) {
    const std::size_t n = p.Size();
    xStar.resize(n);
    uStar.resize(n);
    nStar.resize(n);
    rhoMix.resize(n);
    PredictVelocity(ctx, lat, p, dt);
    AddInterfaceViscosity(ctx, p, dt);
    if (turbulent) AddTurbulentStress(ctx, p, dt);
    UpdateWallDensity(ctx, p);
    BuildPairDensity(ctx, p);
    DetectFreeSurface(ctx, lat, p);
}

/// Velocities the viscous term sees (density_currents.md §2): fluid particles their own; the
/// wall and dummy particles of a no-slip wall, with scheme.wall_velocity = ghost, Adami et
/// al.'s u_g = 2 u_w - sum_f u_f W / sum_f W (the fluid around them mirrored about the wall's
/// velocity u_w), with at_rest the wall layer its own u_w. Marks in viscousPartner[] which
/// non-fluid particles take part (none of a free-slip wall).
void Projection::BuildViscousPartners(const StageContext& ctx, const ParticleArrays& p) {
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    const NeighbourGrid& grid = ctx.grid;
    const std::int32_t* list = grid.Data();
    const auto& walls = ctx.settings.walls;
    const bool ghost = ctx.settings.scheme.wallVelocity == WallVelocity::Ghost;
    uViscous.resize(n);
    viscousPartner.resize(n);
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        uViscous[i] = p.u[i];
        const bool boundary = IsWallType(type[i]) || IsDummyType(type[i]);
        const std::size_t wall = static_cast<std::size_t>(p.group[i]);
        const bool noSlip = boundary && wall < walls.size() && walls[wall].slip == WallSlip::NoSlip;
        // An inlet's buffer takes part with its own velocity, the inflow's.
        viscousPartner[i] = IsFluidType(type[i]) || IsInflowType(type[i]) ||
                            (noSlip && (ghost || IsWallType(type[i])));
        if (!noSlip || !ghost) continue;
        Real sw = 0;
        Vec2 su = Vec2::Zero();
        for (auto k = grid.Begin(i); k < grid.End(i); ++k) {
            const std::int32_t j = list[k];
            if (!IsFluidType(type[j])) continue;
            const Real w = ctx.kernel.W(ctx.Sep(p.x[j], p.x[i]).norm());
            sw += w;
            su += w * p.u[j];
        }
        uViscous[i] = sw > 0 ? Vec2(2 * p.u[i] - su / sw) : p.u[i];
    }
}

void Projection::PredictVelocity(const StageContext& ctx, const LatticeReference& lat,
                                 const ParticleArrays& p, Real dt) {
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    const NeighbourGrid& grid = ctx.grid;
    const std::int32_t* list = grid.Data();
    const SimulationSettings& settings = ctx.settings;
    const Real v0 = ctx.d0 * ctx.d0, nu = settings.fluid.nu;
    const bool hl = settings.scheme.hl;
    const Real kappa = settings.scheme.hlKappa == HlKappa::Consistent ? Real(0.5) : Real(1);
    const Vec2 g = settings.fluid.gravity;
    const auto& x = p.x;
    const auto& u = p.u;
    // scheme.viscous_scale: lattice divides nu by the lattice's Laplacian of |r|^2/4; local
    // scales each pair by 2 / (lambda_i + lambda_j), lambda the particle's own such sum (over
    // its viscous partners), at least the lattice's (a truncated support near a free surface
    // is not amplified); walls and dummies take the lattice's.
    const ViscousScale scale = settings.scheme.viscousScale;
    const Real lambdaLattice = hl ? kappa * lat.lapHl : lat.lapBrookshaw;
    const Real nuScaled = scale == ViscousScale::Lattice ? nu / lambdaLattice : nu;
    if (nu > 0) BuildViscousPartners(ctx, p);
    const std::uint8_t* partner = viscousPartner.data();
    const auto usePartner = [&](std::int32_t j) { return partner[j] != 0; };
    const bool local = scale == ViscousScale::Local && nu > 0;
    if (local) {
        lambda.resize(n);
#pragma omp parallel for schedule(dynamic, 64)
        for (std::size_t i = 0; i < n; ++i) {
            lambda[i] = lambdaLattice;
            if (!IsFluidType(type[i])) continue;
            lambda[i] =
                std::max(lambdaLattice,
                         LaplacianScaleAt(ctx.kernel, hl, kappa, v0, grid.View(x), i,
                                          list + grid.Begin(i), list + grid.End(i), usePartner));
        }
    }
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(type[i])) {
            xStar[i] = x[i];
            uStar[i] = u[i];
            continue;
        }
        Vec2 lap = Vec2::Zero();
        if (nu > 0) {
            lap = LaplacianAt(
                ctx.kernel, hl, kappa, v0, grid.View(x), uViscous.data(), i, list + grid.Begin(i),
                list + grid.End(i), usePartner,
                [&](std::int32_t j) { return local ? 2 / (lambda[i] + lambda[j]) : Real(1); });
        }
        uStar[i] = u[i] + dt * (g + nuScaled * lap);
        xStar[i] = x[i] + dt * uStar[i];
    }
}

/// Interface viscosity (scheme.interface_viscosity; density_currents.md §3, §5): each fluid
/// particle beside a density difference gets nu_I,i = alpha sqrt(g (drho_i / rho0) d0^3), drho_i
/// the largest |rho_j - rho_i| of its fluid neighbours, and the pairs of fluid particles exchange
/// momentum in the Morris form, a_i = sum_j V0 (rho_ij / rho_i) (nu_I,i + nu_I,j) u_ij (r_ij .
/// grad W)/(r^2 + eta^2) with rho_ij = (rho_i + rho_j) / 2, added to u* (and r*). The pair
/// force m_i a_i is equal and opposite and only dissipates; it damps the
/// particle-scale oscillation that grows at a one-spacing density jump at the rate of its
/// buoyancy, about 0.03 sqrt(g' / d0) (the two-layer tanks). Zero where the density is
/// uniform; it falls as d0^1.5 at a sharp jump and as d0^2 in a resolved gradient. Under
/// k-epsilon it tops the particle's eddy viscosity up to nu_I: max(0, nu_I,i - nu_t,i).
void Projection::AddInterfaceViscosity(const StageContext& ctx, const ParticleArrays& p, Real dt) {
    interfaceAccel.clear();
    const Real alpha = ctx.settings.scheme.interfaceViscosity;
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    if (!(alpha > 0) || OneValue(p.type, p.rho, IsFluidType)) return;
    const NeighbourGrid& grid = ctx.grid;
    const std::int32_t* list = grid.Data();
    const Real re = ctx.kernel.Support();
    const Real scale = alpha * std::sqrt(ctx.settings.fluid.gravity.norm() /
                                         ctx.settings.fluid.rho0 * ctx.d0 * ctx.d0 * ctx.d0);
    const auto& x = p.x;
    const auto& u = p.u;
    const auto& rho = p.rho;
    // Under k-epsilon the eddy viscosity already damps the jump: only what it lacks is added.
    const auto& nut = p.nut;
    const bool turbulent =
        ctx.settings.turbulence.model != TurbulenceModelKind::None && nut.size() == n;
    nuInterface.assign(n, 0);
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(type[i])) continue;
        Real jump = 0;
        for (auto k = grid.Begin(i); k < grid.End(i); ++k) {
            const std::int32_t j = list[k];
            const Real diff = std::abs(rho[j] - rho[i]);  // the distance only for a new largest
            if (diff <= jump || !IsFluidType(type[j]) || ctx.Sep(x[i], x[j]).norm() >= re) continue;
            jump = diff;
        }
        nuInterface[i] = std::max(Real(0), scale * std::sqrt(jump) - (turbulent ? nut[i] : 0));
    }
    interfaceAccel.assign(n, Vec2::Zero());
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(type[i])) continue;
        const Vec2 acc = MorrisSum(ctx, x, u, i, [&](std::int32_t j, Real& weight, Real& pair) {
            if (!IsFluidType(type[j])) return false;
            pair = nuInterface[i] + nuInterface[static_cast<std::size_t>(j)];
            weight = (rho[i] + rho[j]) / (2 * rho[i]);
            return pair != 0;
        });
        interfaceAccel[i] = acc;
        uStar[i] += dt * acc;
        xStar[i] += dt * dt * acc;
    }
}

/// Eddy-viscosity stress of k-epsilon (isph.md §11, §12.2) added to u*: Morris form
/// sum_j V0 (nu_t,i + nu_t,j) u_ij (r_ij . grad W)/(r^2 + eta^2) over fluid neighbours; against
/// a wall the pair viscosity is the wall function's 2 (nu_w - nu), so that the wall shear is
/// rho u_tau^2 (the laminar part is already in u*).
void Projection::AddTurbulentStress(const StageContext& ctx, const ParticleArrays& p, Real dt) {
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    const Real nu = ctx.settings.fluid.nu;
    const auto& x = p.x;
    const auto& u = p.u;
    const auto& nut = p.nut;
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(type[i])) continue;
        const Vec2 acc = MorrisSum(ctx, x, u, i, [&](std::int32_t j, Real& pair, Real& one) {
            const bool wall = IsWallType(type[j]);
            if (!IsFluidType(type[j]) && !wall) return false;
            pair = !wall ? nut[i] + nut[j] : nuWall[i] > 0 ? 2 * (nuWall[i] - nu) : nut[i];
            one = 1;
            return true;
        });
        uStar[i] += dt * acc;
        xStar[i] += dt * dt * acc;
    }
}

/// Wall and dummy particles take the Shepard average of their fluid neighbours' density, so the
/// PPE pair weight 2/(rho_i + rho_j) sees the local fluid (variable density); an inlet's buffer
/// its own (the inflow's).
void Projection::UpdateWallDensity(const StageContext& ctx, const ParticleArrays& p) {
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    const NeighbourGrid& grid = ctx.grid;
    const std::int32_t* list = grid.Data();
    const bool nearest = ctx.settings.scheme.pairDensity == PairDensity::Path;
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (IsFluidType(type[i]) || IsInflowType(type[i])) {
            rhoMix[i] = p.rho[i];
        } else if (IsWallType(type[i]) || IsDummyType(type[i])) {
            // One pass for both: the Shepard mean, and the nearest fluid particle (the fluid at
            // the wall particle's mirror point) for scheme.pair_density = "path".
            Real sw = 0, srho = 0, dn = std::numeric_limits<Real>::infinity(), rhoNearest = 0;
            for (auto k = grid.Begin(i); k < grid.End(i); ++k) {
                const std::int32_t j = list[k];
                if (!IsFluidType(type[j])) continue;
                const Vec2 r = ctx.Sep(xStar[j], xStar[i]);
                const Real w = ctx.kernel.W(r.norm());
                sw += w;
                srho += w * p.rho[j];
                if (r.squaredNorm() < dn) {
                    dn = r.squaredNorm();
                    rhoNearest = p.rho[j];
                }
            }
            const bool found = dn < std::numeric_limits<Real>::infinity();
            if (nearest && found)
                rhoMix[i] = rhoNearest;
            else
                rhoMix[i] = sw > 0 ? srho / sw : ctx.settings.fluid.rho0;
        } else {
            rhoMix[i] = ctx.settings.fluid.rho0;
        }
    }
}

/// Free surface at r*: n* < beta n0 (with SurfaceDetection::Asymmetric only where the
/// neighbours lie to one side, see below), or too few neighbours (isph.md §4.1, §3.4).
void Projection::DetectFreeSurface(const StageContext& ctx, const LatticeReference& lat,
                                   ParticleArrays& p) {
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    const NeighbourGrid& grid = ctx.grid;
    const std::int32_t* list = grid.Data();
    const WendlandKernel& kernel = ctx.kernel;
    const Real re = kernel.Support();
    const FreeSurfaceSettings& fs = ctx.settings.freeSurface;
    const Real limit = fs.beta * lat.n0;
    const int minN = fs.minNeighbours;
    const bool asymmetric = fs.detection == SurfaceDetection::Asymmetric;
    const Real lowest = fs.betaMin * lat.n0;
    const Real offset = fs.asymmetry * ctx.d0;
    surfaceCandidate.assign(n, 0);
    // The HS rate at r* (the PPE's source, ComputeRate's sum): with extrapolated wall
    // pressure the wall enters through the boundary pressures, so fluid neighbours only.
    const bool fluidRate = ctx.settings.pressure.wall == WallPressure::Extrapolated;
    rateStar.resize(n);
    // The moments only pressure.surface_pressure = half_spacing reads (SetSurfacePressure).
    const bool keepMoment =
        ctx.settings.pressure.surfacePressure == PressureSettings::SurfacePressure::HalfSpacing;
    surfaceMoment.resize(keepMoment ? n : 0);
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsSolvedType(type[i])) {
            p.surface[i] = 0;
            continue;
        }
        // One pass: n* (all neighbours, isph.md §2.3), the non-dummy neighbour count, the
        // kernel-weighted moment of the neighbourhood, sum_j (r_j - r_i) W_ij, and the rate.
        Real sum = kernel.W(0), rate = 0;
        int count = 0;
        Vec2 moment = Vec2::Zero();
        for (auto k = grid.Begin(i); k < grid.End(i); ++k) {
            const std::int32_t j = list[k];
            const Vec2 rji = ctx.Sep(xStar[j], xStar[i]);
            const Real r = rji.norm();
            const Real w = kernel.W(r);
            sum += w;
            moment += w * rji;
            if ((IsSolvedType(type[j]) || IsInflowType(type[j])) && r < re) ++count;
            if (!fluidRate || IsFluidType(type[j]))
                rate += kernel.dWOverR(r) * rji.dot(uStar[j] - uStar[i]);
        }
        nStar[i] = sum;
        rateStar[i] = rate;
        if (keepMoment) surfaceMoment[i] = moment;
        // Free surface: n* short of the lattice's and, with SurfaceDetection::Asymmetric, the
        // neighbours to one side (or n* below a flat surface's own): a particle with
        // neighbours all round a small gap in the fluid is not one. Given p = 0, such a
        // particle deep in a closed box opened its PPE and drew a hole around itself.
        const bool sparse = sum < limit && (!asymmetric || moment.norm() >= offset * sum);
        const bool certain = count < minN || (asymmetric ? sum < lowest : sparse);
        surfaceCandidate[i] = certain ? 2 : sparse ? 1 : 0;
    }
    // Second pass (SurfaceDetection::Asymmetric): a candidate by n* and its moment alone
    // (kind 1) is a surface only beside another candidate. A free surface is a chain of them;
    // a lone one is a small gap inside the fluid (a stratified shear layer at 5 mm drew one at
    // n* = 0.970 n0 with its moment 0.061 d0, against 0.067 d0 and more at the dam break's
    // surge tip).
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsSolvedType(type[i])) continue;
        std::uint8_t flag = surfaceCandidate[i] != 0;
        if (surfaceCandidate[i] == 1) {
            flag = 0;
            for (auto k = grid.Begin(i); k < grid.End(i) && !flag; ++k) {
                const std::int32_t j = list[k];
                flag = IsSolvedType(type[j]) && surfaceCandidate[j] != 0 &&
                       ctx.Sep(xStar[j], xStar[i]).norm() < re;
            }
        }
        p.surface[i] = flag;
    }
}

/// GC gradient L_i sum_j V0 2/(rho_i + rho_j) (p_j - p_i) grad W over fluid, wall (and, with
/// extrapolated wall pressure, dummy) neighbours (isph.md §9.3).
void Projection::Correct(const StageContext& ctx, ParticleArrays& p, Real dt) {
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    const NeighbourGrid& grid = ctx.grid;
    const std::int32_t* list = grid.Data();
    const Real v0 = ctx.d0 * ctx.d0;
    const bool gc = ctx.settings.scheme.gc;
    const bool withDummies = ctx.settings.pressure.wall == WallPressure::Extrapolated;
    const Real detLimit = Real(0.1) * ctx.detM0;
    const auto& pres = p.p;
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(type[i])) {
            p.x[i] = xStar[i];
            p.u[i] = uStar[i];
            continue;
        }
        // (1/rho) grad f with the pair density of the PPE (isph.md §7.3, PairRho), so a
        // layered fluid at rest is balanced across a density jump.
        const auto gradOverRho = [&](const std::vector<Real>& f) {
            return GradientAt(
                ctx.kernel, v0, grid.View(xStar), f.data(), i, list + grid.Begin(i),
                list + grid.End(i),
                [&](std::int32_t j) {
                    return IsSolvedType(type[j]) ||
                           (withDummies && (IsDummyType(type[j]) || IsInflowType(type[j])));
                },
                gc, detLimit,
                [&](std::int32_t j, const std::int32_t* entry) {
                    return 1 / PairRho(static_cast<std::int32_t>(i), j, entry - list);
                });
        };
        const Vec2 du = -dt * gradOverRho(pres);
        p.u[i] = uStar[i] + du;
        p.x[i] = xStar[i] + dt * du;
        // RelaxationTarget::Position: dr = -dt^2 <(1/rho) grad p_r>, no velocity kick.
        if (relaxApart) p.x[i] -= dt * dt * gradOverRho(pRelax);
    }
}

void Projection::BuildPairDensity(const StageContext& ctx, const ParticleArrays& p) {
    pairRho.clear();
    if (ctx.settings.scheme.pairDensity == PairDensity::Mean) return;
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    const auto present = [](std::uint8_t t) {
        return t != static_cast<std::uint8_t>(ParticleType::Retired);
    };
    if (OneValue(p.type, rhoMix, present)) return;
    const NeighbourGrid& grid = ctx.grid;
    const std::int32_t* list = grid.Data();
    const Real re = ctx.kernel.Support();  // as the operators test it
    const Real jump = ctx.settings.scheme.pairDensityThreshold * ctx.settings.fluid.rho0;
    pairRho.resize(n > 0 ? static_cast<std::size_t>(grid.End(n - 1)) : 0);
    const Real pending = std::numeric_limits<Real>::quiet_NaN();
    // Each pair once, from its lower index: the other row copies it (PathDensity is symmetric).
    // Pairs of nearly one density and entries beyond the support (the list's skin, never used)
    // keep the mean.
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (type[i] == static_cast<std::uint8_t>(ParticleType::Retired)) continue;
        thread_local PathRow row;
        row.centre = -1;
        for (auto q = grid.Begin(i); q < grid.End(i); ++q) {
            const std::int32_t j = list[q];
            Real& out = pairRho[static_cast<std::size_t>(q)];
            out = (rhoMix[i] + rhoMix[j]) / 2;
            if (std::abs(rhoMix[i] - rhoMix[j]) <= jump) continue;
            const Vec2 d = ctx.Sep(xStar[j], xStar[i]);
            if (d.norm() >= re) continue;
            if (static_cast<std::size_t>(j) > i) {
                if (row.centre != static_cast<std::int32_t>(i))
                    GatherPathRow(ctx, p, static_cast<std::int32_t>(i), row);
                out = WalkPath(row, d);
            } else {
                out = pending;
            }
        }
    }
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (type[i] == static_cast<std::uint8_t>(ParticleType::Retired)) continue;
        for (auto q = grid.Begin(i); q < grid.End(i); ++q) {
            Real& out = pairRho[static_cast<std::size_t>(q)];
            if (!std::isnan(out)) continue;
            const std::int32_t j = list[q];
            for (auto m = grid.Begin(j); m < grid.End(j) && std::isnan(out); ++m)
                if (static_cast<std::size_t>(list[m]) == i)
                    out = pairRho[static_cast<std::size_t>(m)];
            if (std::isnan(out)) out = PathDensity(ctx, p, static_cast<std::int32_t>(i), j);
        }
    }
}

Real Projection::PathDensity(const StageContext& ctx, const ParticleArrays& p, std::int32_t i,
                             std::int32_t j) const {
    if (j < i) std::swap(i, j);
    thread_local PathRow row;
    GatherPathRow(ctx, p, i, row);
    return WalkPath(row, ctx.Sep(xStar[j], xStar[i]));
}

void Projection::GatherPathRow(const StageContext& ctx, const ParticleArrays& p, std::int32_t i,
                               PathRow& row) const {
    const NeighbourGrid& grid = ctx.grid;
    const std::int32_t* list = grid.Data();
    const std::uint8_t* type = p.type.data();
    row.centre = i;
    row.rhoCentre = rhoMix[i];
    row.entries.clear();
    for (auto q = grid.Begin(i); q < grid.End(i); ++q) {
        const std::int32_t k = list[q];
        if (type[k] == static_cast<std::uint8_t>(ParticleType::Retired)) continue;
        const Vec2 ck = ctx.Sep(xStar[k], xStar[i]);
        row.entries.push_back({ck, ck.squaredNorm(), rhoMix[k], k});
    }
}

/// Walks the segment from the row's centre i (the lower index of the pair, so that both rows
/// get the same value) to the neighbour j at d from i. The nearest particle changes where the
/// segment crosses a bisector: for the current particle c and a candidate k (positions relative to
/// i) at s = (|k|^2 - |c|^2) / (2 d.(k - c)). A particle owning a point x(s) is nearer to it than i
/// and j are, so it lies in the disc whose diameter is the segment (the disc of radius s|d| about
/// x(s), s <= 1/2, touches i and lies inside it, and likewise from j): k.(k - d) <= 0, within |d| <
/// r_e of i, so in i's list. Candidates outside the disc own no point of the segment and cannot
/// change the walk (a bisector crossed before the true next one would make k nearer than the
/// current owner). Where the segment passes through a corner that several cells share (on a
/// lattice: a diagonal pair passes through the corner of four), their crossings coincide (within
/// PathTieTolerance of the segment, round-off) and the cell the segment enters is the one
/// furthest along it (largest d.k: of cells equidistant from x(s), the nearest to x(s + ds));
/// a further tie goes to the lower index. Taking the lowest index there instead left the walk
/// in a cell it only touched: a diagonal pair across a one-spacing density jump got the
/// density of one side, not the mean, and the choice flipped with round-off, which started the
/// walled two-layer tank's drift along the interface (docs/research/b8-lock-exchange, eleventh
/// stop).
Real Projection::WalkPath(const PathRow& row, const Vec2& d) {
    thread_local std::vector<const PathEntry*> cand;
    cand.clear();
    for (const PathEntry& e : row.entries)
        if (e.c.dot(e.c - d) <= 0) cand.push_back(&e);  // j itself among them (k = d)
    std::int32_t cur = row.centre;
    Vec2 cc = Vec2::Zero();
    Real cc2 = 0, s = 0, integral = 0, rhoCur = row.rhoCentre;
    for (std::size_t cells = 0; cells <= cand.size(); ++cells) {
        Real best = 1;
        const PathEntry* next = nullptr;
        for (const PathEntry* c : cand) {
            if (c->k == cur) continue;
            const Real den = 2 * d.dot(c->c - cc);
            if (den <= 0) continue;  // moving away from k
            const Real sk = (c->c2 - cc2) / den;
            if (sk <= s) continue;
            // At a tie the cell further along the segment, then the lower index.
            const auto enters = [&] {
                const Real along = d.dot(c->c), nextAlong = d.dot(next->c);
                return along > nextAlong || (along == nextAlong && c->k < next->k);
            };
            const bool tie = next && std::abs(sk - best) <= PathTieTolerance;
            if (tie ? enters() : sk < best) {
                best = sk;
                next = c;
            }
        }
        integral += (best - s) * rhoCur;
        if (!next) break;
        s = best;
        cur = next->k;
        cc = next->c;
        cc2 = next->c2;
        rhoCur = next->rho;
    }
    return integral;
}

}  // namespace nigori

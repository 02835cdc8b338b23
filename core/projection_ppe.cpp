// Projection, PPE part (isph.md §6-8, §14 steps 6-8): row numbering, boundary-pressure
// extrapolation, row assembly (HL matrix, HS + ECS source), CSR fill, solve and the wall
// pressures.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "neighbours.h"
#include "pressure_solver.h"
#include "projection.h"
#include "sph_operators.h"
#include "time_step.h"

namespace nigori {
namespace {

/// Sort a row's entries by column and merge repeated columns (a fluid particle reached
/// directly and via walls), summing in the sorted order.
void SortAndMerge(std::vector<std::pair<int, Real>>& e) {
    std::sort(e.begin(), e.end(), [](const auto& p, const auto& q) { return p.first < q.first; });
    std::size_t w = 0;
    for (std::size_t q = 0; q < e.size(); ++q) {
        if (w > 0 && e[w - 1].first == e[q].first) {
            e[w - 1].second += e[q].second;
        } else {
            e[w++] = e[q];
        }
    }
    e.resize(w);
}

}  // namespace

void Projection::RowBlock::Append(const std::vector<std::pair<int, Real>>& e) {
    const std::size_t need = cols.size() + e.size();
    if (need > cols.capacity()) {
        const std::size_t room = std::max(need, cols.size() + cols.size() / 4);
        cols.reserve(room);
        vals.reserve(room);
    }
    for (const auto& [col, val] : e) {
        cols.push_back(col);
        vals.push_back(val);
    }
}

void Projection::Assemble(const StageContext& ctx, const LatticeReference& lat, ParticleArrays& p,
                          Real dt) {
    const SimulationSettings& settings = ctx.settings;
    PpeConstants k;
    k.v0 = ctx.d0 * ctx.d0;
    k.hl = settings.scheme.hl;
    k.kappa = settings.scheme.hlKappa == HlKappa::Consistent ? Real(0.5) : Real(1);
    k.re = ctx.kernel.Support();
    k.extrapolate = settings.pressure.wall == WallPressure::Extrapolated;
    k.hs = settings.scheme.hs;
    k.ecs = settings.scheme.ecs;
    k.n0 = lat.n0;
    k.invN0 = 1 / lat.n0;
    k.relax = settings.scheme.densityRelaxation;
    k.densityTau = FeedbackTimeScale(settings, settings.scheme.densityTime, ctx.d0, dt, ctx.speed);
    relaxApart =
        settings.scheme.relaxationTarget == RelaxationTarget::Position && k.hs && k.relax > 0;
    // The HS rate at r* (rateStar) was summed with n* in DetectFreeSurface.
    const bool meanFree =
        settings.pressure.closedSource == PressureSettings::ClosedSource::MeanFree;
    NumberRows(k.extrapolate, meanFree, p);
    k.dirichlet =
        settings.pressure.surfacePressure == PressureSettings::SurfacePressure::HalfSpacing;
    if (k.dirichlet) SetSurfacePressure(ctx, p);
    if (k.extrapolate) BuildBoundaryExtrapolation(ctx, p, dt);
    const int rows = static_cast<int>(rowParticle.size());
    rowRhs.resize(static_cast<std::size_t>(rows));
    rowRhsRelax.assign(relaxApart ? static_cast<std::size_t>(rows) : 0, 0);
    rowCount.resize(static_cast<std::size_t>(rows));
#pragma omp parallel
    {
#pragma omp single
        {
            const int teams = omp_get_num_threads();
            blocks.resize(static_cast<std::size_t>(teams));
            blockFirstRow.resize(static_cast<std::size_t>(teams) + 1);
            for (int t = 0; t <= teams; ++t)
                blockFirstRow[static_cast<std::size_t>(t)] =
                    static_cast<int>(static_cast<long long>(rows) * t / teams);
        }
        const auto t = static_cast<std::size_t>(omp_get_thread_num());
        // Moved out while it grows (the threads' headers share cache lines in blocks: see
        // NeighbourGrid::BuildLists).
        RowBlock block = std::move(blocks[t]);
        block.cols.clear();
        block.vals.clear();
        std::vector<std::pair<int, Real>> e;
        for (int r = blockFirstRow[t]; r < blockFirstRow[t + 1]; ++r) {
            AssembleRow(ctx, k, p, dt, r, e);
            rowCount[static_cast<std::size_t>(r)] = static_cast<int>(e.size());
            block.Append(e);
        }
        blocks[t] = std::move(block);
    }
    if (solvedRows < rows) {
        // Closed flow: the rows' sum of A p is zero for every p (the held row included), so
        // the source must sum to zero too; remove its mean (serial, in row order).
        const auto removeMean = [rows](std::vector<Real>& rhs) {
            double sum = 0;
            for (int r = 0; r < rows; ++r) sum += rhs[static_cast<std::size_t>(r)];
            const Real mean = static_cast<Real>(sum / rows);
            for (int r = 0; r < rows; ++r) rhs[static_cast<std::size_t>(r)] -= mean;
        };
        removeMean(rowRhs);
        if (relaxApart) removeMean(rowRhsRelax);
    }
    FillSolver(p);
}

/// A PPE row for each non-surface fluid particle (extrapolated walls) or fluid and wall
/// particle (ppe_rows), in index order; the others that carry a pressure get p = 0 (Dirichlet,
/// isph.md §4.3, or not yet extrapolated). Fluid enclosed by walls has no free surface and the
/// PPE no Dirichlet row, so the pressure is defined up to a constant only (a singular
/// matrix): the highest fluid particle (the first in index order among equals) is then held
/// at p = 0, which fixes the constant as a one-particle free surface would. Still water stays
/// at rest so (Hydrostatic.ClosedBoxWithoutFreeSurfaceStaysAtRest); in a flow the small excess
/// of the discrete source, which a closed PPE cannot balance, passes through that particle
/// (docs/research/b8-lock-exchange: the lock exchange under a lid stops at t = 1.3 s at 1 cm),
/// unless (meanFree, pressure.closed_source = "mean_free") the held particle's row is
/// assembled too, after the solved rows, for the source's mean (Assemble).
void Projection::NumberRows(bool extrapolate, bool meanFree, ParticleArrays& p) {
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    unknownIndex.assign(n, -1);
    rowParticle.clear();
    std::size_t pinned = n;
    bool anySurface = false;
    for (std::size_t i = 0; i < n && !anySurface; ++i) {
        if (!IsFluidType(type[i])) continue;
        anySurface = p.surface[i] != 0;
        if (pinned == n || p.x[i].y() > p.x[pinned].y()) pinned = i;
    }
    if (anySurface) pinned = n;
    for (std::size_t i = 0; i < n; ++i) {
        const bool candidate = extrapolate ? IsFluidType(type[i]) : IsSolvedType(type[i]);
        if (candidate && !p.surface[i] && i != pinned) {
            unknownIndex[i] = static_cast<int>(rowParticle.size());
            rowParticle.push_back(static_cast<std::int32_t>(i));
        } else if (IsSolvedType(type[i]) || IsBoundaryType(type[i])) {
            p.p[i] = 0;
        }
    }
    solvedRows = static_cast<int>(rowParticle.size());
    if (meanFree && pinned < n) rowParticle.push_back(static_cast<std::int32_t>(pinned));
}

void Projection::AssembleRow(const StageContext& ctx, const PpeConstants& k,
                             const ParticleArrays& p, Real dt, int r,
                             std::vector<std::pair<int, Real>>& e) {
    const std::uint8_t* type = p.type.data();
    const NeighbourGrid& grid = ctx.grid;
    const std::int32_t* list = grid.Data();
    const std::vector<int>& unknown = unknownIndex;
    const std::int32_t i = rowParticle[static_cast<std::size_t>(r)];
    e.clear();
    Real diag = 0, rhsExtra = 0;
    for (auto q = grid.Begin(i); q < grid.End(i); ++q) {
        const std::int32_t j = list[q];
        const bool boundary = IsBoundaryType(type[j]);
        if (!(IsFluidType(type[j]) || (k.extrapolate ? boundary : IsWallType(type[j])))) continue;
        const Real rr = ctx.Sep(xStar[j], xStar[i]).norm();
        if (rr >= k.re) continue;
        const Real a = LaplacianWeight(ctx.kernel, k.hl, k.kappa, k.v0, rr) / PairRho(i, j, q);
        diag += a;
        if (k.extrapolate && boundary) {
            // p_j = sum_f w_jf p_f + c_j: fold into the fluid columns and the RHS.
            for (auto m = bndOffset[j]; m < bndOffset[j + 1]; ++m) {
                const auto f = static_cast<std::size_t>(bndFluid[static_cast<std::size_t>(m)]);
                const int col = unknown[f];
                if (col >= 0)
                    e.emplace_back(col, -a * bndWeight[static_cast<std::size_t>(m)]);
                else if (k.dirichlet)
                    rhsExtra += a * bndWeight[static_cast<std::size_t>(m)] * p.p[f];
            }
            rhsExtra += a * bndConst[j];
        } else if (unknown[j] >= 0) {
            e.emplace_back(unknown[j], -a);
        } else if (k.dirichlet) {
            rhsExtra += a * p.p[static_cast<std::size_t>(j)];  // a known pressure
        }
    }
    e.emplace_back(r, diag);
    SortAndMerge(e);
    // Source (isph.md §6.2 boxed, §7.4), in the 1/rho form.
    Real src;
    if (k.hs) {
        src = rateStar[i];
        if (k.ecs && IsFluidType(type[i])) {
            const Real eps = (p.n[i] - k.n0) * k.invN0;
            // The second term is a spring of stiffness |Dn/Dt| / (n0 tau) (density_time; with
            // tau = dt, dt / tau is exactly 1 and the old bits stay).
            src += std::abs(eps) * rateN[i] + std::abs(rateN[i]) * eps * (dt / k.densityTau);
        }
        src *= k.invN0 / dt;
        if (IsFluidType(type[i])) {
            const Real relax =
                k.relax * (nStar[i] - k.n0) * k.invN0 / (k.densityTau * k.densityTau);
            // RelaxationTarget::Position: a source of its own, solved apart (Solve).
            if (relaxApart)
                rowRhsRelax[static_cast<std::size_t>(r)] = relax;
            else
                src += relax;
        }
    } else {
        src = (nStar[i] - k.n0) * k.invN0 / (dt * dt);  // Shao & Lo density invariance
    }
    rowRhs[static_cast<std::size_t>(r)] = src + rhsExtra;
}

/// pressure.surface_pressure = half_spacing: p_i = rho_i max(0, -g . n_i) d0 / 2 on every
/// fluid particle flagged free surface that is not a PPE row (NumberRows set it to 0), n_i = -m_i /
/// |m_i| from the moment m_i of DetectFreeSurface (0 where it vanishes), less its part along the
/// nearest wall particle's normal where the surface meets a wall.
void Projection::SetSurfacePressure(const StageContext& ctx, ParticleArrays& p) {
    const std::size_t n = p.Size();
    const Vec2 g = ctx.settings.fluid.gravity;
    const Real half = Real(0.5) * ctx.d0;
    const Real re2 = ctx.kernel.Support() * ctx.kernel.Support();
    const NeighbourGrid& grid = ctx.grid;
    const std::int32_t* list = grid.Data();
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(p.type[i]) || !p.surface[i] || unknownIndex[i] >= 0) continue;
        // Beside a wall the moment tilts (the wall's particles on one side): the surface
        // meets the wall, so its normal is taken along the nearest wall particle's surface.
        Vec2 m = surfaceMoment[i];
        Real nearest = std::numeric_limits<Real>::max();
        Vec2 wallNormal = Vec2::Zero();
        for (auto q = grid.Begin(i); q < grid.End(i); ++q) {
            const std::int32_t j = list[q];
            if (!IsWallType(p.type[j])) continue;
            const Real d = ctx.Sep(xStar[j], xStar[i]).squaredNorm();
            if (d < nearest && d < re2) {
                nearest = d;
                wallNormal = p.normal[j];
            }
        }
        // Where the surface runs along the wall instead (a film on a bed: the moment within
        // 60 degrees of the wall's normal), what is left is noise, and the moment is kept.
        if (wallNormal.squaredNorm() > 0) {
            const Vec2 along = m - m.dot(wallNormal) * wallNormal;
            if (along.norm() >= Real(0.5) * m.norm()) m = along;
        }
        const Real mn = m.norm();
        if (!(mn > 0)) continue;
        const Real down = g.dot(m) / mn;  // -g . n, n = -m / |m|
        p.p[i] = p.rho[i] * std::max(Real(0), down) * half;
    }
}

/// Copy the rows into the solver's CSR arrays, the source into b and the warm start p^n
/// into x.
void Projection::FillSolver(const ParticleArrays& p) {
    const int rows = solvedRows;
    solver->Reserve(rows, rowCount);
    int* outer = solver->OuterIndex();
    int* inner = solver->InnerIndex();
    Real* val = solver->Values();
    const int teams = static_cast<int>(blocks.size());
#pragma omp parallel for schedule(static)
    for (int t = 0; t < teams; ++t) {
        const int first = blockFirstRow[static_cast<std::size_t>(t)];
        const int last = std::min(blockFirstRow[static_cast<std::size_t>(t) + 1], rows);
        if (first >= last) continue;
        const RowBlock& block = blocks[static_cast<std::size_t>(t)];
        // The block's first `last - first` rows (a closed flow's held row, last of all, is
        // assembled but not solved).
        const auto count = static_cast<std::size_t>(outer[last] - outer[first]);
        std::copy_n(block.cols.begin(), count, inner + outer[first]);
        std::copy_n(block.vals.begin(), count, val + outer[first]);
    }
#pragma omp parallel for schedule(static)
    for (int r = 0; r < rows; ++r) {
        solver->b[r] = rowRhs[static_cast<std::size_t>(r)];
        solver->x[r] = p.p[rowParticle[static_cast<std::size_t>(r)]];
    }
}

PpeReport Projection::Solve(const SimulationSettings& s, ParticleArrays& p, bool rebuild) {
    const bool extrapolate = s.pressure.wall == WallPressure::Extrapolated;
    const int rows = solvedRows;
    // Each row's row in the last solve, through its particle (particles are only appended).
    oldRow.resize(static_cast<std::size_t>(rows));
    for (int r = 0; r < rows; ++r) {
        const auto i = static_cast<std::size_t>(rowParticle[static_cast<std::size_t>(r)]);
        oldRow[static_cast<std::size_t>(r)] = i < solvedIndex.size() ? solvedIndex[i] : -1;
    }
    const PressureSolver::Result res = solver->Solve(s.pressure, !extrapolate, rebuild, &oldRow);
    solvedIndex = unknownIndex;
    const bool clamp = s.pressure.clampNegative;
    for (int r = 0; r < rows; ++r) {
        Real pv = solver->x[r];
        if (clamp && pv < 0) pv = 0;
        p.p[rowParticle[static_cast<std::size_t>(r)]] = pv;
    }
    if (extrapolate) ExtrapolateBoundary(p, p.p, true);
    PpeReport report{res.iterations, res.residual, res.converged};
    if (relaxApart) SolveRelaxation(s, p, report);
    return report;
}

/// RelaxationTarget::Position: p_r of the relaxation source alone, with the matrix and
/// preconditioner of the solve just done, from a zero guess (p_r is not state, so a resumed
/// run solves it as the uninterrupted one did). Dirichlet particles take p_r = 0 and the
/// boundary particles the extrapolation's fluid part (the relaxation has no acceleration).
void Projection::SolveRelaxation(const SimulationSettings& s, const ParticleArrays& p,
                                 PpeReport& report) {
    const bool extrapolate = s.pressure.wall == WallPressure::Extrapolated;
    const int rows = solvedRows;
    for (int r = 0; r < rows; ++r) {
        solver->b[r] = rowRhsRelax[static_cast<std::size_t>(r)];
        solver->x[r] = 0;
    }
    const PressureSolver::Result res = solver->SolveAgain(s.pressure, !extrapolate);
    const std::size_t n = p.Size();
    pRelax.assign(n, 0);
    for (int r = 0; r < rows; ++r) pRelax[rowParticle[static_cast<std::size_t>(r)]] = solver->x[r];
    if (extrapolate) ExtrapolateBoundary(p, pRelax, false);
    report.iterations += res.iterations;
    report.residual = std::max(report.residual, res.residual);
    report.converged = report.converged && res.converged;
}

bool Projection::PreconditionerDue(const SimulationSettings& s) const {
    return solver->HierarchyDue(s.pressure);
}

/// f_b = sum_f w_bf f_f (+ c_b where `affine`: the pressure; without it a pressure of no
/// acceleration, the relaxation's) for every wall, dummy and inlet buffer particle (isph.md
/// §3.3).
void Projection::ExtrapolateBoundary(const ParticleArrays& p, std::vector<Real>& f,
                                     bool affine) const {
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
#pragma omp parallel for schedule(static)
    for (std::size_t j = 0; j < n; ++j) {
        if (!IsBoundaryType(type[j])) continue;
        Real v = affine ? bndConst[j] : 0;
        for (auto m = bndOffset[j]; m < bndOffset[j + 1]; ++m)
            v += bndWeight[static_cast<std::size_t>(m)] * f[bndFluid[static_cast<std::size_t>(m)]];
        f[j] = v;
    }
}

/// Boundary pressure as an affine function of the fluid pressures (Adami, Hu & Adams 2012,
/// isph.md §3.3, with g - a_w replaced by the predicted acceleration u*_f / dt of the
/// projection): p_b = sum_f W_bf [p_f + rho_f a_f . (r_b - r_f)] / sum_f W_bf, where a_f is
/// (u*_f - u_b)/dt, or (pressure.wall_acceleration = "normal") its wall-normal part plus
/// the tangential part of g, or ("gravity") Adami's g - a_w (a_w = 0: walls are fixed).
void Projection::BuildBoundaryExtrapolation(const StageContext& ctx, const ParticleArrays& p,
                                            Real dt) {
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    const NeighbourGrid& grid = ctx.grid;
    const std::int32_t* list = grid.Data();
    const bool hs = ctx.settings.scheme.hs;
    const Vec2 g = ctx.settings.fluid.gravity;
    using WallAcceleration = PressureSettings::WallAcceleration;
    const WallAcceleration form = ctx.settings.pressure.wallAcceleration;
    // The density of the fluid between f and the boundary particle (PairDensity::Path), or
    // rho_f (Mean, as Adami et al.).
    const bool path = ctx.settings.scheme.pairDensity == PairDensity::Path;
    bndOffset.assign(n + 1, 0);
    for (std::size_t j = 0; j < n; ++j) {
        std::int64_t c = 0;
        if (IsBoundaryType(type[j])) {
            for (auto k = grid.Begin(j); k < grid.End(j); ++k)
                if (IsFluidType(type[list[k]])) ++c;
        }
        bndOffset[j + 1] = bndOffset[j] + c;
    }
    bndFluid.resize(static_cast<std::size_t>(bndOffset[n]));
    bndWeight.resize(bndFluid.size());
    bndConst.assign(n, 0);
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t j = 0; j < n; ++j) {
        if (!IsBoundaryType(type[j])) continue;
        Real sw = 0, sc = 0;
        std::int64_t at = bndOffset[j];
        for (auto k = grid.Begin(j); k < grid.End(j); ++k) {
            const std::int32_t f = list[k];
            if (!IsFluidType(type[f])) continue;
            const Vec2 rbf = ctx.Sep(xStar[j], xStar[f]);
            const Real w = ctx.kernel.W(rbf.norm());
            // Wall-normal part from the prediction (no penetration), tangential part from
            // gravity (hydrostatics along side walls).
            const Vec2 nb = p.normal[j];
            const Vec2 accP = (uStar[f] - uStar[j]) / dt;
            // Fixed walls: a_w = 0, so Adami's g - a_w is g.
            const Vec2 acc = (!hs || form == WallAcceleration::Gravity) ? g
                             : form == WallAcceleration::Normal
                                 ? Vec2(accP.dot(nb) * nb + (g - g.dot(nb) * nb))
                                 : accP;
            bndFluid[static_cast<std::size_t>(at)] = f;
            bndWeight[static_cast<std::size_t>(at)] = w;
            ++at;
            sw += w;
            sc +=
                w * (path ? PairRho(static_cast<std::int32_t>(j), f, k) : p.rho[f]) * acc.dot(rbf);
        }
        if (sw > 0) {
            for (auto m = bndOffset[j]; m < bndOffset[j + 1]; ++m)
                bndWeight[static_cast<std::size_t>(m)] /= sw;
            bndConst[j] = sc / sw;
        }
    }
}

}  // namespace nigori

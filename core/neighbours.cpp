#include "neighbours.h"

#include <limits>

#include "sph_operators.h"
#include "stage_context.h"
#include "wall_motion.h"

namespace nigori {

DomainBox ResolveDomain(const SimulationSettings& s, const ParticleArrays& p, Real re) {
    if (!s.domain.automatic) {
        DomainBox box{s.domain.lower, s.domain.upper, {}};
        const Vec2 size = s.domain.upper - s.domain.lower;
        if (s.domain.periodicX) box.periodic.period.x() = size.x();
        if (s.domain.periodicY) box.periodic.period.y() = size.y();
        return box;
    }
    Vec2 lo = Vec2::Constant(std::numeric_limits<Real>::max());
    Vec2 hi = Vec2::Constant(std::numeric_limits<Real>::lowest());
    for (const Vec2& x : p.x) {
        lo = lo.cwiseMin(x);
        hi = hi.cwiseMax(x);
    }
    // A moving wall's path to the end of the run (wall[].motion).
    for (const WallPolyline& w : s.walls) {
        if (!w.motion.Moves()) continue;
        ForEachPathSample(w.motion, s.time.end, [&](Real, const Vec2& d) {
            for (const Vec2& q : w.points) {
                lo = lo.cwiseMin(q + d);
                hi = hi.cwiseMax(q + d);
            }
        });
    }
    // Splashes rise and fall back: leave the height of the geometry free above it.
    const Vec2 margin = Vec2::Constant(Real(0.1) * (hi - lo).maxCoeff() + 4 * re);
    return DomainBox{lo - margin, hi + margin + Vec2(0, hi.y() - lo.y()), {}};
}

Real NeighbourSkin(const SimulationSettings& s, Real d0, Real dt) {
    const Real g = s.fluid.gravity.norm();
    return 2 * (s.time.cfl * d0 + g * dt * dt) + (Real(0.1) + s.scheme.listSkin) * d0;
}

void BuildNeighbours(const ParticleArrays& p, const DomainBox& domain, const std::vector<Vec2>& pos,
                     Real radius, NeighbourGrid& g) {
    const std::size_t n = p.Size();
    std::vector<std::uint8_t> binned(n);
    for (std::size_t i = 0; i < n; ++i)
        binned[i] = p.type[i] != static_cast<std::uint8_t>(ParticleType::Retired);
    g.Bin(pos, binned, domain.lower, domain.upper, radius, domain.periodic);
    g.BuildLists(pos, binned, radius);
}

void ComputeNumberDensity(const WendlandKernel& kernel, const NeighbourGrid& g,
                          const ParticleArrays& p, const std::vector<Vec2>& pos,
                          std::vector<Real>& out) {
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    const std::int32_t* list = g.Data();
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsSolvedType(type[i])) continue;
        out[i] = NumberDensityAt(kernel, g.View(pos), i, list + g.Begin(i), list + g.End(i),
                                 [](std::int32_t) { return true; });
    }
}

void ComputeRate(const WendlandKernel& kernel, const NeighbourGrid& g, const ParticleArrays& p,
                 const std::vector<Vec2>& pos, const std::vector<Vec2>& vel, std::vector<Real>& out,
                 bool fluidOnly) {
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    const std::int32_t* list = g.Data();
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsSolvedType(type[i])) continue;
        out[i] = NumberDensityRateAt(
            kernel, g.View(pos), vel.data(), i, list + g.Begin(i), list + g.End(i),
            [&](std::int32_t j) { return !fluidOnly || IsFluidType(type[j]); });
    }
}

void ComputeNumberDensityAndRate(const WendlandKernel& kernel, const NeighbourGrid& g,
                                 const ParticleArrays& p, const std::vector<Vec2>& pos,
                                 const std::vector<Vec2>& vel, std::vector<Real>& n,
                                 std::vector<Real>& rate, bool fluidOnly) {
    const std::size_t count = p.Size();
    const std::uint8_t* type = p.type.data();
    const std::int32_t* list = g.Data();
    const Points x = g.View(pos);
    const Vec2* u = vel.data();
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < count; ++i) {
        if (!IsSolvedType(type[i])) continue;
        // NumberDensityAt over every neighbour and NumberDensityRateAt over the used ones.
        Real sum = kernel.W(0), r = 0;
        for (auto q = g.Begin(i); q < g.End(i); ++q) {
            const std::int32_t j = list[q];
            const Vec2 rji = x.Rji(j, i);
            const Real dist = rji.norm();
            sum += kernel.W(dist);
            if (!fluidOnly || IsFluidType(type[j]))
                r += kernel.dWOverR(dist) * rji.dot(u[j] - u[i]);
        }
        n[i] = sum;
        rate[i] = r;
    }
}

}  // namespace nigori

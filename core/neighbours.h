#pragma once
/// The step's neighbour lists and the number-density sums over them (isph.md §2.3, §5.3):
/// helpers shared by the stages, writing only particle i's own entries.
#include <cmath>
#include <vector>

#include "kernel.h"
#include "neighbour_grid.h"
#include "particles.h"
#include "periodic.h"
#include "settings.h"

namespace nigori {

/// The computational domain (m): fluid particles that leave it are retired, except along a
/// periodic axis, where they come back at their image inside [lower, upper).
struct DomainBox {
    Vec2 lower{0, 0};
    Vec2 upper{0, 0};
    Periodicity periodic;  ///< period = upper - lower along a periodic axis
    bool Contains(const Vec2& x) const {
        const bool px = periodic.period.x() > 0, py = periodic.period.y() > 0;
        return !((!px && (x.x() < lower.x() || x.x() > upper.x())) ||
                 (!py && (x.y() < lower.y() || x.y() > upper.y())));
    }
    /// x at its image inside [lower, upper) along the periodic axes; the shift applied (m).
    Vec2 Wrap(Vec2& x) const {
        Vec2 shift{0, 0};
        for (int a = 0; a < 2; ++a) {
            const Real L = periodic.period[a];
            if (!(L > 0) || !std::isfinite(x[a])) continue;
            const Real k = std::floor((x[a] - lower[a]) / L);
            if (k == 0) continue;
            shift[a] = -k * L;
            x[a] += shift[a];
            if (x[a] >= upper[a]) x[a] = lower[a];  // round-off at the upper side
        }
        return shift;
    }
};

/// settings.domain, or (automatic) the bounding box of the particles with a margin of a tenth
/// of its size plus 4 r_e, and the height of the geometry free above it (splashes rise and
/// fall back). re (m) is the kernel support r_e.
DomainBox ResolveDomain(const SimulationSettings& s, const ParticleArrays& p, Real re);

/// Skin added to r_e for the step's lists (m): relative displacement of a pair within the
/// step (CFL-bounded) plus margin.
Real NeighbourSkin(const SimulationSettings& s, Real d0, Real dt);

/// Bin every particle of p that is not retired at positions pos and list its neighbours
/// within radius (m).
void BuildNeighbours(const ParticleArrays& p, const DomainBox& domain, const std::vector<Vec2>& pos,
                     Real radius, NeighbourGrid& g);

/// n_i = sum_j W(r_ij) including self, for fluid and wall particles (isph.md §2.3), 1/m^2.
void ComputeNumberDensity(const WendlandKernel& kernel, const NeighbourGrid& g,
                          const ParticleArrays& p, const std::vector<Vec2>& pos,
                          std::vector<Real>& out);

/// (Dn/Dt)_i = sum_j W'(r_ij) r_ji . u_ji / r_ij over fluid, wall and dummy neighbours, or
/// fluid neighbours only (isph.md §5.3, eq. in §5.1), for fluid and wall particles;
/// 1/(m^2 s).
void ComputeRate(const WendlandKernel& kernel, const NeighbourGrid& g, const ParticleArrays& p,
                 const std::vector<Vec2>& pos, const std::vector<Vec2>& vel, std::vector<Real>& out,
                 bool fluidOnly);

/// ComputeNumberDensity and ComputeRate at the same positions in one walk (the same bits).
void ComputeNumberDensityAndRate(const WendlandKernel& kernel, const NeighbourGrid& g,
                                 const ParticleArrays& p, const std::vector<Vec2>& pos,
                                 const std::vector<Vec2>& vel, std::vector<Real>& n,
                                 std::vector<Real>& rate, bool fluidOnly);

}  // namespace nigori

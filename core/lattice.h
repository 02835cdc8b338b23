#pragma once
/// Lattice references of the initial square lattice (isph.md §2.3, §9.5, §10.2) and the
/// settings whose 0 means "derive from the lattice".
#include "kernel.h"
#include "settings.h"

namespace nigori {

/// Kernel sums over the square lattice of spacing d0 around one point (all within r_e).
struct LatticeReference {
    Real d0 = 0;          ///< m, lattice spacing; particle volume V0 = d0^2
    Real n0 = 0;          ///< 1/m^2, number density with the self term (isph.md §2.3)
    Real n0w = 0;         ///< 1, MPS weight sum sum_j (r_e / r - 1), the DS reference (§10.3)
    Real detM0 = 0;       ///< 1, det of the GC moment matrix M0 (§9.5)
    Real nSecondRow = 0;  ///< 1/m^2, kernel sum one row below a flat free surface
    Real nFirstRow = 0;   ///< 1/m^2, kernel sum of a particle of a flat free surface
    /// 1, |sum_j (r_j - r_i) W| / (n d0) of a particle of a flat free surface.
    Real firstRowOffset = 0;
    /// 1, the HL Laplacian with kappa = 1 (sum_j V0 K_HL(r) (f_j - f_i)) of f = |r|^2/4, whose
    /// exact Laplacian is 1; the Brookshaw form's likewise (scheme.viscous_scale).
    Real lapHl = 0;
    Real lapBrookshaw = 0;
};

/// The references for kernel k on the lattice of spacing d0.
LatticeReference ComputeLatticeReference(const WendlandKernel& k, Real d0);

/// Settings whose 0 means "from the lattice": d_DS = (1 - cfl) d0 (§10.2), C_DS = 1 / n0w
/// (§10.3), and beta: 0.97 (isph.md §4.1) while a flat surface's second row sits well above
/// it (h <= 1.3 d0), else 0.025 below that row (0.95 at 1.5 d0, 0.90 at 2 d0), so that a wide
/// kernel does not flag the second row as free surface. Values set by the case are kept.
void ResolveAutomatic(const LatticeReference& lat, SimulationSettings& s);

}  // namespace nigori

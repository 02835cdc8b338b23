#include "lattice.h"

#include <algorithm>
#include <cmath>

#include "sph_operators.h"

namespace nigori {

LatticeReference ComputeLatticeReference(const WendlandKernel& kernel, Real d0) {
    // n0 with the self term, the MPS weight sum n0w for the DS coefficient, and det M0 of
    // the GC moment matrix, summed in lattice order.
    LatticeReference lat;
    lat.d0 = d0;
    const Real re = kernel.Support();
    const int reach = static_cast<int>(std::ceil(re / d0)) + 1;
    Mat2 m0 = Mat2::Zero();
    Vec2 firstRowMoment = Vec2::Zero();
    for (int a = -reach; a <= reach; ++a) {
        for (int c = -reach; c <= reach; ++c) {
            const Vec2 rji(a * d0, c * d0);
            const Real r = rji.norm();
            if (r >= re) continue;
            lat.n0 += kernel.W(r);
            if (c <= 1) lat.nSecondRow += kernel.W(r);  // one row below a flat surface
            if (c <= 0) {                               // in a flat surface
                lat.nFirstRow += kernel.W(r);
                firstRowMoment += kernel.W(r) * rji;
            }
            if (a == 0 && c == 0) continue;
            lat.n0w += re / r - 1;
            lat.lapHl += LaplacianWeight(kernel, true, 1, d0 * d0, r) * r * r / 4;
            lat.lapBrookshaw += LaplacianWeight(kernel, false, 1, d0 * d0, r) * r * r / 4;
            m0 -= d0 * d0 * kernel.dWOverR(r) * rji * rji.transpose();
        }
    }
    lat.detM0 = m0.determinant();
    lat.firstRowOffset = firstRowMoment.norm() / (lat.nFirstRow * d0);
    return lat;
}

void ResolveAutomatic(const LatticeReference& lat, SimulationSettings& s) {
    if (s.scheme.dsThreshold <= 0) s.scheme.dsThreshold = AutoDsThreshold;
    if (s.scheme.dsCoefficient <= 0) s.scheme.dsCoefficient = 1 / lat.n0w;
    if (s.freeSurface.beta <= 0)
        s.freeSurface.beta = std::min(Real(0.97), lat.nSecondRow / lat.n0 - Real(0.025));
    if (s.freeSurface.asymmetry <= 0) s.freeSurface.asymmetry = Real(0.2) * lat.firstRowOffset;
    if (s.freeSurface.betaMin <= 0) s.freeSurface.betaMin = Real(0.9) * lat.nFirstRow / lat.n0;
}

}  // namespace nigori

#pragma once
/// SPH operators at one particle, over a neighbour range (isph.md §2, §5, §7, §9). Each
/// takes the neighbour indices [begin, end) and a predicate `use(j)` selecting which
/// neighbours take part; pairs at or beyond the kernel support are skipped. Positions come
/// as Points, whose pairs are at their nearest periodic image (periodic.h).
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "kernel.h"
#include "periodic.h"

namespace nigori {

/// n_i = sum_j W(r_ij) including the self term W(0) (isph.md §2.3), 1/m^2.
template <class Use>
Real NumberDensityAt(const WendlandKernel& k, const Points& x, std::size_t i,
                     const std::int32_t* begin, const std::int32_t* end, Use use) {
    Real sum = k.W(0);
    for (const std::int32_t* p = begin; p != end; ++p)
        if (use(*p)) sum += k.W(x.Distance(*p, i));
    return sum;
}

/// HS rate (Dn/Dt)_i = sum_j W'(r_ij) r_ji . u_ji / r_ij (isph.md §5.3), 1/(m^2 s).
template <class Use>
Real NumberDensityRateAt(const WendlandKernel& k, const Points& x, const Vec2* u, std::size_t i,
                         const std::int32_t* begin, const std::int32_t* end, Use use) {
    Real sum = 0;
    for (const std::int32_t* p = begin; p != end; ++p) {
        if (!use(*p)) continue;
        const Vec2 rji = x.Rji(*p, i);
        sum += k.dWOverR(rji.norm()) * rji.dot(u[*p] - u[i]);
    }
    return sum;
}

/// Laplacian pair weight a_ij = kappa V0 (W'' - W'/r) (HL, isph.md §7.3) or the Brookshaw
/// weight 2 V0 (-W'/r) r^2 / (r^2 + eta^2), eta = 0.1 h (§1.2); 1/m^2.
inline Real LaplacianWeight(const WendlandKernel& k, bool hl, Real kappa, Real v0, Real r) {
    if (hl) return kappa * v0 * k.Khl(r);
    const Real eta2 = Real(0.01) * k.H() * k.H();
    return 2 * v0 * (-k.dWOverR(r)) * r * r / (r * r + eta2);
}

/// <lap phi>_i = sum_j s_ij a_ij (phi_j - phi_i) for a scalar or vector field phi, with the
/// pair scale s_ij = pairScale(j).
template <class T, class Use, class Scale>
T LaplacianAt(const WendlandKernel& k, bool hl, Real kappa, Real v0, const Points& x, const T* phi,
              std::size_t i, const std::int32_t* begin, const std::int32_t* end, Use use,
              Scale pairScale) {
    T sum = phi[i] * Real(0);
    const Real re = k.Support();
    for (const std::int32_t* p = begin; p != end; ++p) {
        if (!use(*p)) continue;
        const Real r = x.Distance(*p, i);
        if (r >= re) continue;
        sum += pairScale(*p) * LaplacianWeight(k, hl, kappa, v0, r) * (phi[*p] - phi[i]);
    }
    return sum;
}

/// <lap phi>_i = sum_j a_ij (phi_j - phi_i).
template <class T, class Use>
T LaplacianAt(const WendlandKernel& k, bool hl, Real kappa, Real v0, const Points& x, const T* phi,
              std::size_t i, const std::int32_t* begin, const std::int32_t* end, Use use) {
    return LaplacianAt(k, hl, kappa, v0, x, phi, i, begin, end, use,
                       [](std::int32_t) { return Real(1); });
}

/// The Laplacian's own sum for f = |r|^2/4 (exact Laplacian 1): sum_j a_ij |r_ij|^2 / 4.
template <class Use>
Real LaplacianScaleAt(const WendlandKernel& k, bool hl, Real kappa, Real v0, const Points& x,
                      std::size_t i, const std::int32_t* begin, const std::int32_t* end, Use use) {
    Real sum = 0;
    const Real re = k.Support();
    for (const std::int32_t* p = begin; p != end; ++p) {
        if (!use(*p)) continue;
        const Real r = x.Distance(*p, i);
        if (r >= re) continue;
        sum += LaplacianWeight(k, hl, kappa, v0, r) * r * r / 4;
    }
    return sum;
}

/// Whether a GC gradient is premultiplied by L_i = M_i^{-1} (into l): gc is set and M_i, summed
/// over `count` neighbours, is well conditioned (det M_i > detLimit) with at least 6 of them
/// (isph.md §9.3, §9.5).
inline bool GcInverse(bool gc, int count, const Mat2& m, Real detLimit, Mat2& l) {
    if (!(gc && count >= 6 && m.determinant() > detLimit)) return false;
    l = m.inverse();
    return true;
}

/// The neighbour loop of the GC gradients: visit(j, w, r_ji) for every used neighbour j within
/// the support (grad_i W = -w r_ji), with M_i = -sum_j V0 w r_ji (x) r_ji summed alongside.
/// Returns whether to premultiply by L_i = M_i^{-1} (into l): gc is set and M_i is well
/// conditioned (det M_i > detLimit) with at least 6 neighbours (isph.md §9.3, §9.5).
template <class Use, class Visit>
bool GcNeighbourSum(const WendlandKernel& k, Real v0, const Points& x, std::size_t i,
                    const std::int32_t* begin, const std::int32_t* end, Use use, bool gc,
                    Real detLimit, Visit visit, Mat2& l) {
    Mat2 m = Mat2::Zero();
    int count = 0;
    const Real re = k.Support();
    for (const std::int32_t* p = begin; p != end; ++p) {
        if (!use(*p)) continue;
        const Vec2 rji = x.Rji(*p, i);
        const Real r = rji.norm();
        if (r >= re) continue;
        const Real w = k.dWOverR(r);
        if constexpr (std::is_invocable_v<Visit&, std::int32_t, Real, const Vec2&,
                                          const std::int32_t*>)
            visit(*p, w, rji, p);  // the list entry too (per-pair data kept by entry)
        else
            visit(*p, w, rji);
        m -= v0 * w * rji * rji.transpose();
        ++count;
    }
    return GcInverse(gc, count, m, detLimit, l);
}

/// Gradient of f at i: sum_j V0 s_ij (f_j - f_i) grad_i W, premultiplied by L_i = M_i^{-1}
/// when gc is set and M_i is well conditioned (GcNeighbourSum; the plain sum otherwise).
/// s_ij = pairScale(j), or pairScale(j, entry) with j's entry in i's neighbour list (e.g. the
/// inverse of a pair density); 1 for a plain gradient.
template <class Use, class Scale>
Vec2 GradientAt(const WendlandKernel& k, Real v0, const Points& x, const Real* f, std::size_t i,
                const std::int32_t* begin, const std::int32_t* end, Use use, bool gc, Real detLimit,
                Scale pairScale) {
    Vec2 grad = Vec2::Zero();
    Mat2 l;
    const auto add = [&](std::int32_t j, Real w, const Vec2& rji, const std::int32_t* entry) {
        Real scale;
        if constexpr (std::is_invocable_v<Scale&, std::int32_t, const std::int32_t*>)
            scale = pairScale(j, entry);
        else
            scale = pairScale(j);
        grad -= v0 * scale * (f[j] - f[i]) * w * rji;
    };
    if (GcNeighbourSum(k, v0, x, i, begin, end, use, gc, detLimit, add, l)) return l * grad;
    return grad;
}

/// Plain (unscaled) gradient.
template <class Use>
Vec2 GradientAt(const WendlandKernel& k, Real v0, const Points& x, const Real* f, std::size_t i,
                const std::int32_t* begin, const std::int32_t* end, Use use, bool gc,
                Real detLimit) {
    return GradientAt(k, v0, x, f, i, begin, end, use, gc, detLimit,
                      [](std::int32_t) { return Real(1); });
}

/// Gradients for Fickian particle shifting (Lind et al. 2012) at i.
struct ShiftingGradients {
    Vec2 tensile = Vec2::Zero();  ///< sum_j V0 (1 + R (W_ij / W(d0))^n) grad_i W_ij, 1/m
    Vec2 plain = Vec2::Zero();    ///< grad C_i = sum_j V0 grad_i W_ij, 1/m
};

/// grad C_i of the kernel sum C_i = sum_j V0 W_ij, plain and with Lind's anti-clumping
/// factor 1 + R (W_ij / W(d0))^n (R = 0.2, n = 4), which gives close pairs extra weight.
/// also(j, r_ji, r) is called for each neighbour it sums (within the support), so that
/// another sum over the same pairs shares the walk.
template <class Use, class Also>
ShiftingGradients ShiftingGradientAt(const WendlandKernel& k, Real v0, Real d0, const Points& x,
                                     std::size_t i, const std::int32_t* begin,
                                     const std::int32_t* end, Use use, Also also,
                                     Real tensileR = 0.2, int tensileN = 4) {
    ShiftingGradients out;
    const Real re = k.Support();
    const Real wd0 = k.W(d0);
    for (const std::int32_t* p = begin; p != end; ++p) {
        if (!use(*p)) continue;
        const Vec2 rji = x.Rji(*p, i);
        const Real r = rji.norm();
        if (r >= re) continue;
        also(*p, rji, r);
        const Vec2 gradW = -k.dWOverR(r) * rji;  // grad_i W = W'(r) r_ij / r
        const Real ratio = k.W(r) / wd0;
        Real factor = 1;
        for (int m = 0; m < tensileN; ++m) factor *= ratio;
        out.plain += v0 * gradW;
        out.tensile += v0 * (1 + tensileR * factor) * gradW;
    }
    return out;
}

template <class Use>
ShiftingGradients ShiftingGradientAt(const WendlandKernel& k, Real v0, Real d0, const Points& x,
                                     std::size_t i, const std::int32_t* begin,
                                     const std::int32_t* end, Use use, Real tensileR = 0.2,
                                     int tensileN = 4) {
    return ShiftingGradientAt(
        k, v0, d0, x, i, begin, end, use, [](std::int32_t, const Vec2&, Real) {}, tensileR,
        tensileN);
}

/// The GC gradients of both components of u summed pair by pair, alongside another walk
/// (GcNeighbourSum's sums over the pairs Add() is given, in the same order).
struct VectorGradientSum {
    Vec2 gx = Vec2::Zero(), gy = Vec2::Zero();
    Mat2 m = Mat2::Zero();
    int count = 0;
    /// The pair (i, j) at r_ji, r < r_e.
    void Add(const WendlandKernel& k, Real v0, const Vec2* u, std::size_t i, std::int32_t j,
             const Vec2& rji, Real r) {
        const Real w = k.dWOverR(r);
        gx -= v0 * Real(1) * (u[j].x() - u[i].x()) * w * rji;
        gy -= v0 * Real(1) * (u[j].y() - u[i].y()) * w * rji;
        m -= v0 * w * rji * rji.transpose();
        ++count;
    }
    /// {grad u_x, grad u_y}, premultiplied by M^-1 as GcNeighbourSum decides.
    std::pair<Vec2, Vec2> Result(bool gc, Real detLimit) const {
        Mat2 l;
        if (GcInverse(gc, count, m, detLimit, l)) return {l * gx, l * gy};
        return {gx, gy};
    }
};

/// Fickian shift dr = -D grad C, its length capped at maxLength; with a (unit) free-surface
/// normal, only the part tangential to the surface is kept (Lind et al. 2012).
inline Vec2 ShiftDisplacement(const Vec2& gradC, Real diffusion, Real maxLength,
                              const Vec2* surfaceNormal = nullptr) {
    Vec2 dr = -diffusion * gradC;
    if (surfaceNormal) dr -= dr.dot(*surfaceNormal) * *surfaceNormal;
    const Real len = dr.norm();
    if (len > maxLength) dr *= maxLength / len;
    return dr;
}

}  // namespace nigori

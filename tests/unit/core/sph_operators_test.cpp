// Operator patch tests of isph.md §15.1 on a square lattice and a jittered one.
#include "core/sph_operators.h"

#include <gtest/gtest.h>

#include <random>

namespace nigori {
namespace {

struct Patch {
    std::vector<Vec2> x;
    std::vector<std::int32_t> others;  ///< every particle but the centre
    std::size_t centre = 0;
    Real d0 = 0.01;

    Patch(Real jitter, unsigned seed = 1) {
        std::mt19937 rng(seed);
        std::uniform_real_distribution<Real> u(-jitter, jitter);
        const int m = 6;
        for (int a = -m; a <= m; ++a)
            for (int b = -m; b <= m; ++b) {
                Vec2 p(a * d0, b * d0);
                if (a != 0 || b != 0) p += d0 * Vec2(u(rng), u(rng));
                if (a == 0 && b == 0) centre = x.size();
                x.push_back(p);
            }
        for (std::size_t j = 0; j < x.size(); ++j)
            if (j != centre) others.push_back(static_cast<std::int32_t>(j));
    }
    const std::int32_t* Begin() const { return others.data(); }
    const std::int32_t* End() const { return others.data() + others.size(); }
};

const auto All = [](std::int32_t) { return true; };

TEST(SphOperators, GcGradientExactForLinearFields) {
    for (Real jitter : {0.0, 0.1}) {
        const Patch patch(jitter);
        const WendlandKernel k(1.2 * patch.d0);
        const Vec2 grad(3.5, -9810.0);
        std::vector<Real> f(patch.x.size());
        for (std::size_t j = 0; j < f.size(); ++j) f[j] = 100.0 + grad.dot(patch.x[j]);
        const Vec2 g = GradientAt(k, patch.d0 * patch.d0, Points{patch.x.data(), {}}, f.data(),
                                  patch.centre, patch.Begin(), patch.End(), All, true, 0);
        EXPECT_LT((g - grad).norm() / grad.norm(), 1e-10) << "jitter " << jitter;
    }
}

TEST(SphOperators, UncorrectedGradientLatticeFactor) {
    const Patch patch(0.0);
    const WendlandKernel k(1.2 * patch.d0);
    std::vector<Real> f(patch.x.size());
    for (std::size_t j = 0; j < f.size(); ++j) f[j] = patch.x[j].x();
    const Vec2 g = GradientAt(k, patch.d0 * patch.d0, Points{patch.x.data(), {}}, f.data(),
                              patch.centre, patch.Begin(), patch.End(), All, false, 0);
    EXPECT_NEAR(g.x(), 0.964, 1e-3);  // isph.md §2.2 table
    EXPECT_NEAR(g.y(), 0.0, 1e-12);
}

TEST(SphOperators, HlLaplacianOfRSquaredNearFour) {
    // isph.md §15.1: 3.842 (h = 1.2 d0), 4.121 (1.3), 4.014 (1.5), 4.023 (2.0).
    const struct {
        Real ratio, value;
    } rows[] = {{1.2, 3.842}, {1.3, 4.121}, {1.5, 4.014}, {2.0, 4.023}};
    const Patch patch(0.0);
    std::vector<Real> f(patch.x.size());
    for (std::size_t j = 0; j < f.size(); ++j) f[j] = patch.x[j].squaredNorm();
    for (const auto& row : rows) {
        const WendlandKernel k(row.ratio * patch.d0);
        const Real lap = LaplacianAt(k, true, 0.5, patch.d0 * patch.d0, Points{patch.x.data(), {}},
                                     f.data(), patch.centre, patch.Begin(), patch.End(), All);
        EXPECT_NEAR(lap, row.value, 2e-3) << "h/d0 = " << row.ratio;
        EXPECT_NEAR(lap, 4.0, 0.2);  // within 5 % of the exact 4
    }
    // Brookshaw (HL off) at h = 1.2 d0: 3.855 without eta (§2.2 table), 3.814 with eta = 0.1 h.
    const WendlandKernel k(1.2 * patch.d0);
    const Real lapB = LaplacianAt(k, false, 0.5, patch.d0 * patch.d0, Points{patch.x.data(), {}},
                                  f.data(), patch.centre, patch.Begin(), patch.End(), All);
    EXPECT_NEAR(lapB, 3.814, 1e-3);
}

TEST(SphOperators, HsRateZeroForTranslationAndLatticeDivergence) {
    for (Real jitter : {0.0, 0.1}) {
        const Patch patch(jitter, 3);
        const WendlandKernel k(1.2 * patch.d0);
        std::vector<Vec2> u(patch.x.size(), Vec2(0.7, -1.3));
        const Real rate = NumberDensityRateAt(k, Points{patch.x.data(), {}}, u.data(), patch.centre,
                                              patch.Begin(), patch.End(), All);
        EXPECT_EQ(rate, 0.0);
    }
    const Patch patch(0.0);
    const WendlandKernel k(1.2 * patch.d0);
    std::vector<Vec2> u(patch.x.size());
    for (std::size_t j = 0; j < u.size(); ++j) u[j] = Vec2(patch.x[j].x(), 0);
    const Real rate = NumberDensityRateAt(k, Points{patch.x.data(), {}}, u.data(), patch.centre,
                                          patch.Begin(), patch.End(), All);
    const Real n0 = NumberDensityAt(k, Points{patch.x.data(), {}}, patch.centre, patch.Begin(),
                                    patch.End(), All);
    EXPECT_NEAR(-patch.d0 * patch.d0 * rate, 0.964, 1e-3);  // = SPH divergence (§15.1)
    EXPECT_NEAR(-rate / n0, 0.947, 1e-3);
    EXPECT_NEAR(n0 * patch.d0 * patch.d0, 1.0180, 1e-4);
}

// Fickian shifting (Lind et al. 2012): no shift on a uniform lattice, a displaced particle is
// moved back toward its site, and a particle on a free surface is not moved off it.
TEST(SphOperators, ShiftingLeavesUniformLatticeUnchanged) {
    const Patch patch(0.0);
    const WendlandKernel k(1.2 * patch.d0);
    const ShiftingGradients g =
        ShiftingGradientAt(k, patch.d0 * patch.d0, patch.d0, Points{patch.x.data(), {}},
                           patch.centre, patch.Begin(), patch.End(), All);
    // Scale: one pair term V0 |grad W| ~ d0^2 / h^3 ~ 1e2 1/m.
    EXPECT_LT(g.plain.norm(), 1e-10);
    EXPECT_LT(g.tensile.norm(), 1e-10);
    const Vec2 dr = ShiftDisplacement(g.tensile, 1e-5, 0.1 * patch.d0);
    EXPECT_LT(dr.norm(), 1e-14);
}

TEST(SphOperators, ShiftingMovesPerturbedParticlesTowardUniformity) {
    const Real d0 = 0.01;
    const WendlandKernel k(1.2 * d0);
    const Real v0 = d0 * d0;
    // Diffusion of the form A h |u| dt with A = 2, |u| = 0.1 m/s, dt = 4 ms.
    const Real diffusion = 2 * k.H() * 0.1 * 0.004;
    for (const Vec2& offset : {Vec2(0.1, 0.05), Vec2(-0.2, 0.0), Vec2(0.03, -0.15)}) {
        Patch patch(0.0);
        patch.x[patch.centre] = d0 * offset;
        const ShiftingGradients g = ShiftingGradientAt(
            k, v0, d0, Points{patch.x.data(), {}}, patch.centre, patch.Begin(), patch.End(), All);
        const Vec2 dr = ShiftDisplacement(g.tensile, diffusion, 0.1 * d0);
        EXPECT_LT(dr.dot(offset), 0) << offset.transpose();
        const Vec2 moved = patch.x[patch.centre] + dr;
        EXPECT_LT(moved.norm(), patch.x[patch.centre].norm()) << offset.transpose();
        EXPECT_LE(dr.norm(), 0.1 * d0 * (1 + 1e-12));
    }
    // A jittered patch: every interior particle's shift lowers the spread of C.
    const Patch jittered(0.15, 7);
    std::vector<std::int32_t> all(jittered.x.size());
    for (std::size_t j = 0; j < all.size(); ++j) all[j] = static_cast<std::int32_t>(j);
    auto spreadOfC = [&](const std::vector<Vec2>& x) {
        std::vector<Real> c;
        for (std::size_t i = 0; i < x.size(); ++i) {
            if (x[i].cwiseAbs().maxCoeff() > 2.5 * d0) continue;  // interior, full support
            std::vector<std::int32_t> nb;
            for (std::int32_t j : all)
                if (static_cast<std::size_t>(j) != i) nb.push_back(j);
            c.push_back(
                NumberDensityAt(k, Points{x.data(), {}}, i, nb.data(), nb.data() + nb.size(), All));
        }
        Real mean = 0, var = 0;
        for (Real v : c) mean += v / c.size();
        for (Real v : c) var += (v - mean) * (v - mean) / c.size();
        return std::sqrt(var) / mean;
    };
    std::vector<Vec2> x = jittered.x;
    const Real before = spreadOfC(x);
    for (int it = 0; it < 5; ++it) {
        std::vector<Vec2> dr(x.size(), Vec2::Zero());
        for (std::size_t i = 0; i < x.size(); ++i) {
            if (x[i].cwiseAbs().maxCoeff() > 3.5 * d0) continue;  // the outer rows stay put
            std::vector<std::int32_t> nb;
            for (std::int32_t j : all)
                if (static_cast<std::size_t>(j) != i) nb.push_back(j);
            const ShiftingGradients g = ShiftingGradientAt(k, v0, d0, Points{x.data(), {}}, i,
                                                           nb.data(), nb.data() + nb.size(), All);
            dr[i] = ShiftDisplacement(g.tensile, diffusion, 0.1 * d0);
        }
        for (std::size_t i = 0; i < x.size(); ++i) x[i] += dr[i];
    }
    EXPECT_LT(spreadOfC(x), 0.7 * before);
}

TEST(SphOperators, ShiftingIsTangentialAtAFreeSurface) {
    const Real d0 = 0.01;
    const WendlandKernel k(1.2 * d0);
    const Real v0 = d0 * d0;
    // The lower half of a lattice, the centre on the top row and displaced along it.
    std::vector<Vec2> x;
    std::vector<std::int32_t> others;
    std::size_t centre = 0;
    for (int a = -6; a <= 6; ++a)
        for (int b = -6; b <= 0; ++b) {
            if (a == 0 && b == 0) centre = x.size();
            x.emplace_back(a * d0, b * d0);
        }
    x[centre] = Vec2(0.2 * d0, 0);
    for (std::size_t j = 0; j < x.size(); ++j)
        if (j != centre) others.push_back(static_cast<std::int32_t>(j));
    const ShiftingGradients g = ShiftingGradientAt(
        k, v0, d0, Points{x.data(), {}}, centre, others.data(), others.data() + others.size(), All);
    // Without the surface treatment the shift would push the particle out of the fluid.
    const Vec2 free = ShiftDisplacement(g.tensile, 1e-5, 0.1 * d0);
    EXPECT_GT(free.y(), 0);
    const Vec2 normal(0, 1);
    const Vec2 dr = ShiftDisplacement(g.tensile, 1e-5, 0.1 * d0, &normal);
    EXPECT_EQ(dr.y(), 0.0);
    EXPECT_LT(dr.x(), 0);  // back toward its site along the surface
}

}  // namespace
}  // namespace nigori

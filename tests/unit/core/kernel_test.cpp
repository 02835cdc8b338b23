#include "core/kernel.h"

#include <gtest/gtest.h>

#include <cmath>

namespace nigori {
namespace {

TEST(WendlandKernel, IntegratesToOne) {
    const WendlandKernel k(0.013);
    // Radial quadrature: int_0^2h W(r) 2 pi r dr (midpoint rule, 20000 cells).
    const int n = 20000;
    const Real dr = k.Support() / n;
    Real sum = 0;
    for (int i = 0; i < n; ++i) {
        const Real r = (i + Real(0.5)) * dr;
        sum += k.W(r) * 2 * Pi * r * dr;
    }
    EXPECT_NEAR(sum, 1.0, 1e-6);
}

TEST(WendlandKernel, DerivativesMatchFiniteDifferences) {
    const WendlandKernel k(0.5);
    for (Real r = 0.05; r < 0.99; r += 0.07) {
        const Real e = 1e-6;
        const Real d1 = (k.W(r + e) - k.W(r - e)) / (2 * e);
        const Real d2 = (k.W(r + e) - 2 * k.W(r) + k.W(r - e)) / (e * e);
        EXPECT_NEAR(k.dW(r), d1, 1e-6 * std::abs(k.dW(0.5)));
        EXPECT_NEAR(k.dWOverR(r) * r, k.dW(r), 1e-12);
        EXPECT_NEAR(k.d2W(r), d2, 1e-3 * std::abs(k.d2W(0)));
        EXPECT_NEAR(k.Khl(r), k.d2W(r) - k.dWOverR(r), 1e-9 * std::abs(k.d2W(0)));
        EXPECT_GE(k.Khl(r), 0);
    }
    EXPECT_EQ(k.W(1.0), 0);
    EXPECT_EQ(k.dW(1.2), 0);
}

TEST(WendlandKernel, LatticeMomentsMatchSpec) {
    // isph.md §2.2 table: sum_j V0 W_ij over the square lattice, self included.
    const Real d0 = 0.01;
    const struct {
        Real ratio, sum;
    } rows[] = {{1.0, 1.0376}, {1.2, 1.0180}, {1.3, 1.0105}, {1.5, 1.0051}};
    for (const auto& row : rows) {
        const WendlandKernel k(row.ratio * d0);
        Real sum = 0;
        for (int a = -4; a <= 4; ++a)
            for (int b = -4; b <= 4; ++b) sum += d0 * d0 * k.W(d0 * std::hypot(a, b));
        EXPECT_NEAR(sum, row.sum, 1e-4) << "h/d0 = " << row.ratio;
    }
}

}  // namespace
}  // namespace nigori

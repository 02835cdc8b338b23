#include "core/neighbour_grid.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <random>

namespace nigori {
namespace {

// Issue 15 item 8: a domain of +-1e300 m put every particle in one cell (the cell count
// overflowed an int), and the search went quadratic. The grid is clipped to the particles.
TEST(NeighbourGrid, AHugeDomainKeepsTheGridSmallAndTheListsRight) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<Real> u(0, 1);
    const std::size_t n = 2000;
    std::vector<Vec2> x(n);
    std::vector<std::uint8_t> all(n, 1);
    for (auto& xi : x) xi = Vec2(u(rng), u(rng));
    x[0] = Vec2(3e5, -2e5);  // one particle far away: larger cells, still a bounded grid
    const Real radius = 0.03;
    for (const Real extent : {Real(1e300), Real(1e6), Real(2)}) {
        SCOPED_TRACE(extent);
        NeighbourGrid g;
        g.Bin(x, all, Vec2(-extent, -extent), Vec2(extent, extent), radius);
        EXPECT_LE(static_cast<double>(g.NumCells()), NeighbourGrid::MaxCells(n));
        g.BuildLists(x, all, radius);
        for (std::size_t i = 0; i < n; i += 7) {
            std::vector<std::int32_t> expect, got;
            for (std::size_t j = 0; j < n; ++j)
                if (j != i && (x[j] - x[i]).norm() < radius)
                    expect.push_back(static_cast<std::int32_t>(j));
            got.assign(g.Data() + g.Begin(i), g.Data() + g.End(i));
            std::sort(got.begin(), got.end());
            ASSERT_EQ(got, expect) << "particle " << i;
        }
        // Without the far particle the cells stay those of the radius: a linear search.
        if (extent == Real(1e300)) EXPECT_LT(g.TotalPairs(), 20 * n);
    }
}

TEST(NeighbourGrid, ListsEqualBruteForce) {
    std::mt19937 rng(42);
    std::uniform_real_distribution<Real> ux(-0.3, 1.1), uy(-0.2, 0.7);
    const std::size_t n = 3000;
    std::vector<Vec2> x(n);
    std::vector<std::uint8_t> binned(n, 1), centre(n, 1);
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = Vec2(ux(rng), uy(rng));
        binned[i] = (i % 17) != 0;  // some particles are not binned (retired)
        centre[i] = (i % 5) != 0;   // some have no list of their own
    }
    const Real radius = 0.037;
    NeighbourGrid g;
    // The grid covers less than the particles: outliers are clamped into border cells.
    g.Bin(x, binned, Vec2(0, 0), Vec2(1, 0.5), radius);
    g.BuildLists(x, centre, radius);
    for (std::size_t i = 0; i < n; ++i) {
        std::vector<std::int32_t> expect, got;
        if (centre[i] && binned[i]) {
            for (std::size_t j = 0; j < n; ++j)
                if (j != i && binned[j] && (x[j] - x[i]).norm() < radius)
                    expect.push_back(static_cast<std::int32_t>(j));
        }
        got.assign(g.Data() + g.Begin(i), g.Data() + g.End(i));
        std::sort(got.begin(), got.end());
        ASSERT_EQ(got, expect) << "particle " << i;
    }
    // Point query.
    std::vector<std::int32_t> q;
    g.Query(x, Vec2(0.5, 0.25), radius, q);
    std::vector<std::int32_t> expect;
    for (std::size_t j = 0; j < n; ++j)
        if (binned[j] && (x[j] - Vec2(0.5, 0.25)).norm() < radius)
            expect.push_back(static_cast<std::int32_t>(j));
    EXPECT_EQ(q, expect);
}

TEST(NeighbourGrid, ListOrderIndependentOfThreads) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<Real> u(0, 1);
    std::vector<Vec2> x(5000);
    for (auto& p : x) p = Vec2(u(rng), u(rng));
    std::vector<std::uint8_t> all(x.size(), 1);
    auto build = [&](int threads) {
        omp_set_num_threads(threads);
        NeighbourGrid g;
        g.Bin(x, all, Vec2(0, 0), Vec2(1, 1), 0.03);
        g.BuildLists(x, all, 0.03);
        return std::vector<std::int32_t>(g.Data(), g.Data() + g.TotalPairs());
    };
    const auto one = build(1);
    const auto two = build(2);
    omp_set_num_threads(2);
    EXPECT_EQ(one, two);
}

}  // namespace
}  // namespace nigori

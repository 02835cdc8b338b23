// PPE solver on a manufactured problem: 5-point Poisson on a square with Dirichlet walls,
// exact discrete solution p = sin(pi x) sin(pi y) scaled; right-hand side from A p.
#include "core/pressure_solver.h"

#include <gtest/gtest.h>

#include <cmath>

namespace nigori {
namespace {

/// The 5-point matrix of an m x my grid (row b m + a), couplings west / centre / east along a
/// and -1 along b.
void AssembleGrid(PressureSolver& s, int m, int my, Real west, Real centre, Real east) {
    const int rows = m * my;
    std::vector<int> counts(static_cast<std::size_t>(rows));
    auto id = [m](int a, int b) { return b * m + a; };
    for (int b = 0; b < my; ++b)
        for (int a = 0; a < m; ++a)
            counts[static_cast<std::size_t>(id(a, b))] =
                1 + (a > 0) + (a < m - 1) + (b > 0) + (b < my - 1);
    s.Reserve(rows, counts);
    int* inner = s.InnerIndex();
    Real* val = s.Values();
    for (int b = 0; b < my; ++b)
        for (int a = 0; a < m; ++a) {
            int at = s.OuterIndex()[id(a, b)];
            auto put = [&](int c, Real v) { inner[at] = c, val[at] = v, ++at; };
            if (b > 0) put(id(a, b - 1), -1);
            if (a > 0) put(id(a - 1, b), west);
            put(id(a, b), centre);
            if (a < m - 1) put(id(a + 1, b), east);
            if (b < my - 1) put(id(a, b + 1), -1);
        }
}

void Assemble(PressureSolver& s, int m, Real skew, PressureSolver::Vector& exact) {
    AssembleGrid(s, m, m, -1 - skew, 4, -1 + skew);
    exact.resize(m * m);
    for (int b = 0; b < m; ++b)
        for (int a = 0; a < m; ++a)
            exact[b * m + a] =
                1000 * std::sin(Pi * (a + 1) / (m + 1)) * std::sin(Pi * (b + 1) / (m + 1));
    s.b = s.Matrix() * exact;
}

TEST(PressureSolver, SolvesManufacturedProblem) {
    for (auto pre :
         {Preconditioner::Jacobi, Preconditioner::IncompleteCholesky, Preconditioner::Amg}) {
        for (Real skew : {0.0, 0.2}) {
            PressureSolver s;
            PressureSolver::Vector exact;
            Assemble(s, 40, skew, exact);
            s.x.setZero();
            PressureSettings ps;
            ps.preconditioner = pre;
            ps.maxIterations = 5000;
            const auto r = s.Solve(ps, skew == 0);
            EXPECT_TRUE(r.converged);
            EXPECT_LT(r.residual, 1e-8);
            EXPECT_LT((s.x - exact).norm() / exact.norm(), 1e-5);
        }
    }
}

TEST(PressureSolver, WarmStartFromSolutionNeedsNoIterations) {
    PressureSolver s;
    PressureSolver::Vector exact;
    Assemble(s, 20, 0, exact);
    s.x = exact;
    PressureSettings ps;
    const auto r = s.Solve(ps, true);
    EXPECT_LE(r.iterations, 1);
    EXPECT_LT(r.residual, 1e-8);
}

/// Rows of an m x m grid's problem kept in the (m, m - 1) grid: the same numbering b m + a.
std::vector<int> Identity(int rows) {
    std::vector<int> map(static_cast<std::size_t>(rows));
    for (int r = 0; r < rows; ++r) map[static_cast<std::size_t>(r)] = r;
    return map;
}

TEST(PressureSolver, AKeptHierarchyGivesTheBitsOfAFreshOneOnTheSameMatrix) {
    PressureSettings ps;
    ps.preconditioner = Preconditioner::Amg;
    for (Real skew : {0.0, 0.2}) {
        PressureSolver kept, fresh;
        PressureSolver::Vector exact;
        Assemble(kept, 40, skew, exact);
        Assemble(fresh, 40, skew, exact);
        kept.x.setZero();
        kept.Solve(ps, skew == 0);  // builds
        EXPECT_FALSE(kept.HierarchyDue(ps));
        kept.x.setZero();
        fresh.x.setZero();
        const std::vector<int> map = Identity(40 * 40);
        const auto a = kept.Solve(ps, skew == 0, false, &map);
        const auto b = fresh.Solve(ps, skew == 0);
        EXPECT_EQ(a.iterations, b.iterations);
        EXPECT_EQ(kept.x, fresh.x);  // bit for bit
    }
}

TEST(PressureSolver, AKeptHierarchySolvesAChangedSystemAndIsBuiltAgainWhenDue) {
    PressureSettings ps;
    ps.preconditioner = Preconditioner::Amg;
    ps.amgReuse = 3;
    PressureSolver s;
    PressureSolver::Vector exact;
    Assemble(s, 40, 0.2, exact);
    s.x.setZero();
    const auto built = s.Solve(ps, false);
    ASSERT_TRUE(built.converged);
    // The next system, as a time step changes it: the grid's top row gone (its rows are not
    // in the map) and the couplings 1-2 % off, solved with the kept coarse levels.
    // 40 x 39: a grid one row shorter has the same numbering for the rows it keeps.
    AssembleGrid(s, 40, 39, -1.22, 4.04, -0.79);
    PressureSolver::Vector exactSmaller(40 * 39);
    for (int r = 0; r < 40 * 39; ++r) exactSmaller[r] = 100 * std::cos(0.01 * r);
    s.b = s.Matrix() * exactSmaller;
    EXPECT_FALSE(s.HierarchyDue(ps));
    const std::vector<int> map = Identity(40 * 39);
    s.x.setZero();
    const auto second = s.Solve(ps, false, false, &map);
    EXPECT_TRUE(second.converged);
    EXPECT_LT(second.residual, 1e-8);
    EXPECT_LT((s.x - exactSmaller).norm() / exactSmaller.norm(), 1e-6);
    EXPECT_LE(second.iterations, built.iterations + 2) << "the kept levels still precondition";
    const bool grew = second.iterations > built.iterations + AmgReuseMargin;
    EXPECT_EQ(s.HierarchyDue(ps), grew);
    if (!grew) {
        s.x.setZero();
        s.Solve(ps, false, false, &map);
        EXPECT_TRUE(s.HierarchyDue(ps)) << "served amg_reuse = 3 solves";
    }
}

}  // namespace
}  // namespace nigori

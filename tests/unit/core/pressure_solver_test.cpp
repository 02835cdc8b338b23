// PPE solver on a manufactured problem: 5-point Poisson on a square with Dirichlet walls,
// exact discrete solution p = sin(pi x) sin(pi y) scaled; right-hand side from A p.
#include "core/pressure_solver.h"

#include <gtest/gtest.h>

#include <cmath>

namespace nigori {
namespace {

void Assemble(PressureSolver& s, int m, Real skew, PressureSolver::Vector& exact) {
    const int rows = m * m;
    std::vector<int> counts(static_cast<std::size_t>(rows));
    auto id = [m](int a, int b) { return b * m + a; };
    for (int b = 0; b < m; ++b)
        for (int a = 0; a < m; ++a)
            counts[static_cast<std::size_t>(id(a, b))] =
                1 + (a > 0) + (a < m - 1) + (b > 0) + (b < m - 1);
    s.Reserve(rows, counts);
    int* inner = s.InnerIndex();
    Real* val = s.Values();
    for (int b = 0; b < m; ++b)
        for (int a = 0; a < m; ++a) {
            int at = s.OuterIndex()[id(a, b)];
            auto put = [&](int c, Real v) { inner[at] = c, val[at] = v, ++at; };
            if (b > 0) put(id(a, b - 1), -1);
            if (a > 0) put(id(a - 1, b), -1 - skew);
            put(id(a, b), 4);
            if (a < m - 1) put(id(a + 1, b), -1 + skew);
            if (b < m - 1) put(id(a, b + 1), -1);
        }
    exact.resize(rows);
    for (int b = 0; b < m; ++b)
        for (int a = 0; a < m; ++a)
            exact[id(a, b)] =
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

}  // namespace
}  // namespace nigori

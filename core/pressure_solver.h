#pragma once
/// Sparse symmetric PPE solve: preconditioned CG (Jacobi or incomplete Cholesky) with warm
/// start (isph.md §8). The matrix is assembled by the caller straight into CSR arrays.
#include <Eigen/Sparse>
#include <memory>
#include <vector>

#include "settings.h"

namespace nigori {

class AmgPreconditioner;  // amg_preconditioner.h

class PressureSolver {
  public:
    using SpMat = Eigen::SparseMatrix<Real, Eigen::RowMajor, int>;
    using Vector = Eigen::Matrix<Real, Eigen::Dynamic, 1>;

    struct Result {
        int iterations = 0;
        Real residual = 0;  ///< relative residual |b - Ax| / |b|
        bool converged = true;
    };

    /// Shape the matrix for `rows` unknowns with rowCounts[r] entries in row r; then fill
    /// InnerIndex()/Values() for row r in [OuterIndex()[r], OuterIndex()[r+1]).
    void Reserve(int rows, const std::vector<int>& rowCounts);
    int* OuterIndex() { return A.outerIndexPtr(); }
    int* InnerIndex() { return A.innerIndexPtr(); }
    Real* Values() { return A.valuePtr(); }

    Vector b;  ///< right-hand side
    Vector x;  ///< initial guess on entry, solution on exit

    PressureSolver();
    ~PressureSolver();

    /// Solve A x = b with CG (symmetric A) or BiCGSTAB. Inner indices of every row must be
    /// sorted ascending. With the multigrid preconditioner, the hierarchy of an earlier solve
    /// is kept (AmgPreconditioner::Refresh) unless `rebuild` is set or HierarchyDue(s);
    /// oldRow[r] is the row of the last solve that row r continues (-1: none), nullptr when
    /// the rows do not continue the last solve's (then it is built anew).
    Result Solve(const PressureSettings& s, bool symmetric, bool rebuild = true,
                 const std::vector<int>* oldRow = nullptr);
    /// Whether the next Solve() builds its preconditioner anew whatever its arguments: no
    /// hierarchy is kept, it has served pressure.amg_reuse solves, or the last solve took
    /// more than AmgReuseMargin iterations beyond the first one with it.
    bool HierarchyDue(const PressureSettings& s) const;
    /// Solve the matrix of the last Solve() again for a new b (x the guess): with its
    /// preconditioner as that solve left it (the kept hierarchy is not counted as served).
    Result SolveAgain(const PressureSettings& s, bool symmetric);

    const SpMat& Matrix() const { return A; }

  private:
    /// False (and res, x set) where A x = b is not solved: no rows, b = 0 (x = 0) or a
    /// non-finite system (x = NaN).
    bool Solvable(Result& res);
    /// The Krylov solve of A x = b with preconditioner `pre` (Amg: the kept hierarchy).
    Result Krylov(const PressureSettings& s, bool symmetric, Preconditioner pre);

    SpMat A;
    std::unique_ptr<AmgPreconditioner> amg;  ///< the kept hierarchy (null: none)
    int served = 0;                          ///< solves the kept hierarchy has served
    int builtIterations = 0;                 ///< iterations of the solve that built it
    int lastIterations = 0;                  ///< iterations of the last solve with it
};

}  // namespace nigori

#pragma once
/// Sparse symmetric PPE solve: preconditioned CG (Jacobi or incomplete Cholesky) with warm
/// start (isph.md §8). The matrix is assembled by the caller straight into CSR arrays.
#include <Eigen/Sparse>

#include "settings.h"

namespace nigori {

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

    /// Solve A x = b with CG (symmetric A) or BiCGSTAB. Inner indices of every row must be
    /// sorted ascending.
    Result Solve(const PressureSettings& s, bool symmetric);

    const SpMat& Matrix() const { return A; }

  private:
    SpMat A;
};

}  // namespace nigori

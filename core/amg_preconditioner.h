#pragma once
/// Smoothed-aggregation algebraic multigrid (Vanek, Mandel & Brezina 1996) used as the
/// preconditioner of the PPE Krylov solve: one V-cycle with damped-Jacobi smoothing per
/// application. Krylov iterations with a Jacobi preconditioner grow like the number of
/// particles across the domain; with this V-cycle they stay nearly constant.
///
/// Design: aggregation is greedy over rows in index order (deterministic), with strong
/// connections |a_ij| >= theta max_k |a_ik|; the tentative prolongator is piecewise constant,
/// smoothed once with (I - omega D^-1 A), omega = 2/3 (the PPE matrix is weakly diagonally
/// dominant, so rho(D^-1 A) <= 2); coarse operators are Galerkin P^T A P; the coarsest level
/// is solved with a dense LU. Every product runs row by row, so the result does not depend
/// on the number of threads.
#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <optional>
#include <vector>

#include "base.h"

namespace nigori {

class AmgPreconditioner {
  public:
    using Scalar = Real;
    using StorageIndex = int;
    using SpMat = Eigen::SparseMatrix<Real, Eigen::RowMajor, int>;
    using Vector = Eigen::Matrix<Real, Eigen::Dynamic, 1>;
    using Op = Eigen::Map<const SpMat>;  ///< a level's operator, read in place
    enum { ColsAtCompileTime = Eigen::Dynamic, MaxColsAtCompileTime = Eigen::Dynamic };

    AmgPreconditioner() = default;

    template <class MatType>
    AmgPreconditioner& analyzePattern(const MatType&) {
        return *this;
    }
    /// Builds the hierarchy. The finest operator is `a` itself, read in place through its CSR
    /// arrays (not copied: a copy cost 1 % of a step and its memory), so `a` must stay alive
    /// and unchanged while the preconditioner is applied, as it does within one Krylov solve.
    template <class MatType>
    AmgPreconditioner& factorize(const MatType& a) {
        if (!a.isCompressed()) {  // not met by the PPE's matrices; kept correct for any caller
            ownedFine = SpMat(a);
            ownedFine.makeCompressed();
            return factorize(ownedFine);
        }
        fine.emplace(static_cast<int>(a.rows()), static_cast<int>(a.cols()),
                     static_cast<int>(a.nonZeros()), a.outerIndexPtr(), a.innerIndexPtr(),
                     a.valuePtr());
        Setup();
        return *this;
    }
    template <class MatType>
    AmgPreconditioner& compute(const MatType& a) {
        return factorize(a);
    }
    /// Takes `a` as the finest operator while keeping the coarse levels of the last
    /// factorize(): the smoother reads a's own diagonal, and the prolongator's row of a's row
    /// r is the kept one's row oldRow[r] (none where oldRow[r] < 0: a row new since, which
    /// the smoother alone corrects). The V-cycle stays a fixed linear operator, symmetric
    /// when a is, so a Krylov solve with it converges as with a fresh hierarchy while the
    /// matrix is near the one it was built from, at no setup cost (Galerkin products,
    /// aggregation). False, and nothing done, without a hierarchy of two levels or more.
    bool Refresh(const SpMat& a, const std::vector<int>& oldRow);
    /// One V-cycle approximating A^-1 b.
    template <class Rhs>
    Vector solve(const Rhs& b) const {
        return Cycle(0, Vector(b));
    }

    Eigen::ComputationInfo info() const { return Eigen::Success; }
    Eigen::Index rows() const { return levels.empty() ? 0 : fine->rows(); }
    Eigen::Index cols() const { return rows(); }
    int NumLevels() const { return static_cast<int>(levels.size()); }

  private:
    struct Level {
        SpMat a;         ///< operator on this level (empty on level 0: `fine` holds it)
        Vector invDiag;  ///< omega / a_ii (damped Jacobi)
        SpMat p;         ///< prolongation to this level from the next coarser one
        SpMat r;         ///< restriction P^T
    };

    /// Operator of level l: the caller's matrix on level 0, the Galerkin product below.
    Op Operator(std::size_t l) const;
    void Setup();
    Vector Cycle(std::size_t l, const Vector& b) const;

    std::optional<Op> fine;  ///< the finest operator: the caller's matrix
    SpMat ownedFine;         ///< a compressed copy, only for an uncompressed input
    std::vector<Level> levels;
    Eigen::PartialPivLU<Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>> coarse;
};

}  // namespace nigori

#include "pressure_solver.h"

#include <Eigen/IterativeLinearSolvers>
#include <cmath>
#include <limits>

#include "amg_preconditioner.h"

namespace nigori {
namespace {

/// Eigen's preconditioner interface over the hierarchy PressureSolver keeps across solves
/// (set up by the solver before the Krylov solve, not by compute()).
struct KeptAmg {
    using Scalar = Real;
    using StorageIndex = int;
    enum { ColsAtCompileTime = Eigen::Dynamic, MaxColsAtCompileTime = Eigen::Dynamic };
    const AmgPreconditioner* amg = nullptr;
    template <class M>
    KeptAmg& analyzePattern(const M&) {
        return *this;
    }
    template <class M>
    KeptAmg& factorize(const M&) {
        return *this;
    }
    template <class M>
    KeptAmg& compute(const M&) {
        return *this;
    }
    template <class Rhs>
    AmgPreconditioner::Vector solve(const Rhs& b) const {
        return amg->solve(b);
    }
    Eigen::ComputationInfo info() const { return Eigen::Success; }
};

}  // namespace

PressureSolver::PressureSolver() = default;
PressureSolver::~PressureSolver() = default;

bool PressureSolver::HierarchyDue(const PressureSettings& s) const {
    return !amg || served >= s.amgReuse || lastIterations > builtIterations + AmgReuseMargin;
}

void PressureSolver::Reserve(int rows, const std::vector<int>& rowCounts) {
    A.resize(rows, rows);
    A.data().clear();
    int total = 0;
    for (int r = 0; r < rows; ++r) total += rowCounts[static_cast<std::size_t>(r)];
    A.resizeNonZeros(total);
    int* outer = A.outerIndexPtr();
    outer[0] = 0;
    for (int r = 0; r < rows; ++r) outer[r + 1] = outer[r] + rowCounts[static_cast<std::size_t>(r)];
    b.resize(rows);
    x.resize(rows);
}

PressureSolver::Result PressureSolver::Solve(const PressureSettings& s, bool symmetric,
                                             bool rebuild, const std::vector<int>* oldRow) {
    Result res;
    if (!Solvable(res)) {
        amg.reset();
        return res;
    }
    Preconditioner pre = s.preconditioner;
    if (pre == Preconditioner::Auto)
        pre = A.rows() >= AutoAmgRows ? Preconditioner::Amg : Preconditioner::Jacobi;
    if (pre == Preconditioner::Amg) {
        const bool kept =
            !rebuild && !HierarchyDue(s) && oldRow != nullptr && amg->Refresh(A, *oldRow);
        if (!kept) {
            if (!amg) amg = std::make_unique<AmgPreconditioner>();
            amg->compute(A);
            served = 0;
        }
        res = Krylov(s, symmetric, pre);
        ++served;
        lastIterations = res.iterations;
        if (!kept) builtIterations = res.iterations;
        return res;
    }
    amg.reset();
    return Krylov(s, symmetric, pre);
}

PressureSolver::Result PressureSolver::SolveAgain(const PressureSettings& s, bool symmetric) {
    Result res;
    if (!Solvable(res)) return res;
    const Preconditioner pre = amg                                        ? Preconditioner::Amg
                               : s.preconditioner == Preconditioner::Auto ? Preconditioner::Jacobi
                                                                          : s.preconditioner;
    return Krylov(s, symmetric, pre);
}

bool PressureSolver::Solvable(Result& res) {
    if (A.rows() == 0) return false;
    const Real bnorm = b.norm();
    // A non-finite system (a blown-up state: NaN densities) is not solved: the multigrid
    // setup, whose strength tests all pass for NaN, grew dense coarse levels without bound
    // (12 GB; found by the case-file fuzzer, issue 15). The solution is NaN, so the step
    // reports non-finite values (after stage ppe_solve) and the run stops there.
    if (!std::isfinite(bnorm) ||
        !Eigen::Map<const Vector>(A.valuePtr(), A.nonZeros()).allFinite()) {
        x.setConstant(std::numeric_limits<Real>::quiet_NaN());
        res.converged = false;
        res.residual = std::numeric_limits<Real>::quiet_NaN();
        return false;
    }
    if (bnorm == 0) {
        x.setZero();
        return false;
    }
    return true;
}

PressureSolver::Result PressureSolver::Krylov(const PressureSettings& s, bool symmetric,
                                              Preconditioner pre) {
    Result res;
    const Real bnorm = b.norm();
    auto run = [&](auto& cg) {
        cg.setTolerance(s.tolerance);
        cg.setMaxIterations(s.maxIterations);
        cg.compute(A);
        x = s.warmStart ? Vector(cg.solveWithGuess(b, x)) : Vector(cg.solve(b));
        res.iterations = static_cast<int>(cg.iterations());
        res.residual = (b - A * x).norm() / bnorm;
        res.converged = cg.info() == Eigen::Success;
    };
    if (pre == Preconditioner::Amg) {
        if (symmetric) {
            Eigen::ConjugateGradient<SpMat, Eigen::Lower | Eigen::Upper, KeptAmg> cg;
            cg.preconditioner().amg = amg.get();
            run(cg);
        } else {
            Eigen::BiCGSTAB<SpMat, KeptAmg> bicg;
            bicg.preconditioner().amg = amg.get();
            run(bicg);
        }
    } else if (!symmetric) {
        if (pre == Preconditioner::IncompleteCholesky) {
            Eigen::BiCGSTAB<SpMat, Eigen::IncompleteLUT<Real>> bicg;
            bicg.preconditioner().setDroptol(1e-4);
            run(bicg);
        } else {
            Eigen::BiCGSTAB<SpMat, Eigen::DiagonalPreconditioner<Real>> bicg;
            run(bicg);
        }
    } else if (pre == Preconditioner::IncompleteCholesky) {
        Eigen::ConjugateGradient<
            SpMat, Eigen::Lower | Eigen::Upper,
            Eigen::IncompleteCholesky<Real, Eigen::Lower, Eigen::AMDOrdering<int>>>
            cg;
        run(cg);
    } else {
        Eigen::ConjugateGradient<SpMat, Eigen::Lower | Eigen::Upper,
                                 Eigen::DiagonalPreconditioner<Real>>
            cg;
        run(cg);
    }
    return res;
}

}  // namespace nigori

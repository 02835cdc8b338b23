#include "pressure_solver.h"

#include <Eigen/IterativeLinearSolvers>
#include <cmath>
#include <limits>

#include "amg_preconditioner.h"

namespace nigori {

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

PressureSolver::Result PressureSolver::Solve(const PressureSettings& s, bool symmetric) {
    Result res;
    if (A.rows() == 0) return res;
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
        return res;
    }
    if (bnorm == 0) {
        x.setZero();
        return res;
    }
    auto run = [&](auto& cg) {
        cg.setTolerance(s.tolerance);
        cg.setMaxIterations(s.maxIterations);
        cg.compute(A);
        x = s.warmStart ? Vector(cg.solveWithGuess(b, x)) : Vector(cg.solve(b));
        res.iterations = static_cast<int>(cg.iterations());
        res.residual = (b - A * x).norm() / bnorm;
        res.converged = cg.info() == Eigen::Success;
    };
    Preconditioner pre = s.preconditioner;
    if (pre == Preconditioner::Auto)
        pre = A.rows() >= AutoAmgRows ? Preconditioner::Amg : Preconditioner::Jacobi;
    if (pre == Preconditioner::Amg) {
        if (symmetric) {
            Eigen::ConjugateGradient<SpMat, Eigen::Lower | Eigen::Upper, AmgPreconditioner> cg;
            run(cg);
        } else {
            Eigen::BiCGSTAB<SpMat, AmgPreconditioner> bicg;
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

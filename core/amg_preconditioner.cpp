#include "amg_preconditioner.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace nigori {
namespace {

constexpr Real Theta = 0.5;          ///< strength threshold relative to the row maximum
constexpr Real Omega = Real(2) / 3;  ///< Jacobi damping (smoother and prolongator)
constexpr int CoarsestSize = 200;    ///< solve directly below this many unknowns
constexpr int MaxLevels = 12;

using SpMat = AmgPreconditioner::SpMat;
using Op = AmgPreconditioner::Op;

/// An owned level matrix, read in place.
Op View(const SpMat& m) {
    return Op(static_cast<int>(m.rows()), static_cast<int>(m.cols()),
              static_cast<int>(m.nonZeros()), m.outerIndexPtr(), m.innerIndexPtr(), m.valuePtr());
}

/// Greedy aggregation; returns the aggregate of each row and the number of aggregates.
int Aggregate(const Op& a, std::vector<int>& agg) {
    const int n = static_cast<int>(a.rows());
    agg.assign(static_cast<std::size_t>(n), -1);
    std::vector<Real> rowMax(static_cast<std::size_t>(n), 0);
    for (int i = 0; i < n; ++i)
        for (Op::InnerIterator it(a, i); it; ++it)
            if (it.col() != i) rowMax[i] = std::max(rowMax[i], std::abs(it.value()));
    auto strong = [&](int i, const Op::InnerIterator& it) {
        return it.col() != i && std::abs(it.value()) >= Theta * rowMax[i];
    };
    int count = 0;
    // Pass 1: seeds whose strong neighbourhood is still free.
    for (int i = 0; i < n; ++i) {
        if (agg[i] >= 0) continue;
        bool free = true;
        for (Op::InnerIterator it(a, i); it && free; ++it)
            if (strong(i, it) && agg[it.col()] >= 0) free = false;
        if (!free) continue;
        agg[i] = count;
        for (Op::InnerIterator it(a, i); it; ++it)
            if (strong(i, it)) agg[it.col()] = count;
        ++count;
    }
    // Pass 2: join the aggregate of the strongest aggregated neighbour (or start one).
    std::vector<int> pass2(agg);
    for (int i = 0; i < n; ++i) {
        if (agg[i] >= 0) continue;
        Real best = -1;
        for (Op::InnerIterator it(a, i); it; ++it) {
            if (it.col() == i || agg[it.col()] < 0) continue;
            if (std::abs(it.value()) > best) {
                best = std::abs(it.value());
                pass2[i] = agg[it.col()];
            }
        }
        if (pass2[i] < 0) pass2[i] = count++;
    }
    agg = pass2;
    return count;
}

/// C = A B (Gustavson, row by row with a dense accumulator; each thread takes one contiguous
/// block of rows into a buffer of its own, then copies it into place; the columns of a row are
/// sorted and summed in the order of A's and B's entries, so the result does not depend on the
/// number of threads).
SpMat Multiply(const Op& a, const Op& b) {
    const int rows = static_cast<int>(a.rows()), cols = static_cast<int>(b.cols());
    const int* aOuter = a.outerIndexPtr();
    const int* aInner = a.innerIndexPtr();
    const Real* aVal = a.valuePtr();
    const int* bOuter = b.outerIndexPtr();
    const int* bInner = b.innerIndexPtr();
    const Real* bVal = b.valuePtr();
    std::vector<int> outer(static_cast<std::size_t>(rows) + 1, 0);
    SpMat c(rows, cols);
    int teams = 1;
#pragma omp parallel
    {
#pragma omp single
        teams = omp_get_num_threads();
        const int t = omp_get_thread_num();
        const int r0 = static_cast<int>(static_cast<long long>(rows) * t / teams);
        const int r1 = static_cast<int>(static_cast<long long>(rows) * (t + 1) / teams);
        // The thread's own buffers (vectors of one array, their headers shared cache lines
        // and each push_back invalidated the other thread's: see NeighbourGrid::BuildLists).
        std::vector<int> oc;
        std::vector<Real> ov;
        {
            std::vector<Real> acc(static_cast<std::size_t>(cols), 0);
            std::vector<int> mark(static_cast<std::size_t>(cols), -1);
            std::vector<int> touched;
            for (int i = r0; i < r1; ++i) {
                touched.clear();
                for (int ka = aOuter[i]; ka < aOuter[i + 1]; ++ka) {
                    const int j = aInner[ka];
                    const Real av = aVal[ka];
                    for (int kb = bOuter[j]; kb < bOuter[j + 1]; ++kb) {
                        const int col = bInner[kb];
                        if (mark[static_cast<std::size_t>(col)] != i) {
                            mark[static_cast<std::size_t>(col)] = i;
                            acc[static_cast<std::size_t>(col)] = 0;
                            touched.push_back(col);
                        }
                        acc[static_cast<std::size_t>(col)] += av * bVal[kb];
                    }
                }
                std::sort(touched.begin(), touched.end());
                for (const int col : touched) {
                    oc.push_back(col);
                    ov.push_back(acc[static_cast<std::size_t>(col)]);
                }
                outer[static_cast<std::size_t>(i) + 1] = static_cast<int>(touched.size());
            }
        }
#pragma omp barrier
#pragma omp single
        {
            for (int i = 0; i < rows; ++i)
                outer[static_cast<std::size_t>(i) + 1] += outer[static_cast<std::size_t>(i)];
            c.resizeNonZeros(outer.back());
            std::copy(outer.begin(), outer.end(), c.outerIndexPtr());
        }
        const int at = outer[static_cast<std::size_t>(r0)];
        std::copy(oc.begin(), oc.end(), c.innerIndexPtr() + at);
        std::copy(ov.begin(), ov.end(), c.valuePtr() + at);
    }
    return c;
}

}  // namespace

AmgPreconditioner::Op AmgPreconditioner::Operator(std::size_t l) const {
    return l == 0 ? *fine : View(levels[l].a);
}

void AmgPreconditioner::Setup() {
    levels.clear();
    SpMat next;  // the Galerkin operator of the level to come
    while (true) {
        levels.emplace_back();
        if (levels.size() > 1) levels.back().a = std::move(next);
        Level& lv = levels.back();
        const Op a = Operator(levels.size() - 1);
        const int n = static_cast<int>(a.rows());
        lv.invDiag.resize(n);
        for (int i = 0; i < n; ++i) {
            const Real d = a.coeff(i, i);
            lv.invDiag[i] = d != 0 ? Omega / d : 0;
        }
        if (n <= CoarsestSize || static_cast<int>(levels.size()) >= MaxLevels) {
            coarse.compute(Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>(a));
            break;
        }
        std::vector<int> agg;
        const int nc = Aggregate(a, agg);
        if (nc >= n) {  // no coarsening possible: stop here
            coarse.compute(Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>(a));
            break;
        }
        // Smoothed prolongator P = (I - omega D^-1 A) P0, P0 the aggregate indicator: row i
        // holds, per aggregate J met in row i of A, delta_iJ - omega / a_ii sum_{j in J} a_ij.
        std::vector<int> outer(static_cast<std::size_t>(n) + 1, 0);
        std::vector<int> inner;
        std::vector<Real> val;
        inner.reserve(static_cast<std::size_t>(a.nonZeros()));
        val.reserve(static_cast<std::size_t>(a.nonZeros()));
        std::vector<std::pair<int, Real>> row;
        for (int i = 0; i < n; ++i) {
            row.clear();
            for (Op::InnerIterator it(a, i); it; ++it) {
                Real v = -lv.invDiag[i] * it.value();
                if (it.col() == i) v += 1;
                row.emplace_back(agg[static_cast<std::size_t>(it.col())], v);
            }
            std::sort(row.begin(), row.end(),
                      [](const auto& x, const auto& y) { return x.first < y.first; });
            for (std::size_t k = 0; k < row.size(); ++k) {
                if (k > 0 && row[k].first == row[k - 1].first) {
                    val.back() += row[k].second;
                } else {
                    inner.push_back(row[k].first);
                    val.push_back(row[k].second);
                }
            }
            outer[static_cast<std::size_t>(i) + 1] = static_cast<int>(inner.size());
        }
        lv.p = Eigen::Map<const SpMat>(n, nc, static_cast<int>(inner.size()), outer.data(),
                                       inner.data(), val.data());
        lv.r = SpMat(lv.p.transpose());
        next = Multiply(View(lv.r), View(Multiply(a, View(lv.p))));
    }
}

bool AmgPreconditioner::Refresh(const SpMat& a, const std::vector<int>& oldRow) {
    if (levels.size() < 2 || !a.isCompressed() || oldRow.size() != std::size_t(a.rows()))
        return false;
    Level& lv = levels[0];
    const int n = static_cast<int>(a.rows()), nOld = static_cast<int>(lv.p.rows());
    bool same = n == nOld;
    for (int r = 0; r < n && same; ++r) same = oldRow[static_cast<std::size_t>(r)] == r;
    if (!same) {
        const int* outer = lv.p.outerIndexPtr();
        std::vector<int> rowStart(static_cast<std::size_t>(n) + 1, 0);
        for (int r = 0; r < n; ++r) {
            const int m = oldRow[static_cast<std::size_t>(r)];
            if (m >= nOld) return false;
            rowStart[static_cast<std::size_t>(r) + 1] =
                rowStart[static_cast<std::size_t>(r)] + (m >= 0 ? outer[m + 1] - outer[m] : 0);
        }
        SpMat p(n, lv.p.cols());
        p.resizeNonZeros(rowStart.back());
        std::copy(rowStart.begin(), rowStart.end(), p.outerIndexPtr());
        for (int r = 0; r < n; ++r) {
            const int m = oldRow[static_cast<std::size_t>(r)];
            if (m < 0) continue;
            std::copy(lv.p.innerIndexPtr() + outer[m], lv.p.innerIndexPtr() + outer[m + 1],
                      p.innerIndexPtr() + rowStart[static_cast<std::size_t>(r)]);
            std::copy(lv.p.valuePtr() + outer[m], lv.p.valuePtr() + outer[m + 1],
                      p.valuePtr() + rowStart[static_cast<std::size_t>(r)]);
        }
        lv.p = std::move(p);
        lv.r = SpMat(lv.p.transpose());
    }
    ownedFine = SpMat();
    fine.emplace(n, n, static_cast<int>(a.nonZeros()), a.outerIndexPtr(), a.innerIndexPtr(),
                 a.valuePtr());
    lv.invDiag.resize(n);
    for (int i = 0; i < n; ++i) {
        const Real d = fine->coeff(i, i);
        lv.invDiag[i] = d != 0 ? Omega / d : 0;
    }
    return true;
}

namespace {

/// Entries from which a level's sweeps and transfers run on several threads (Eigen's own
/// threshold for its sparse products is 20 000): below it, a parallel region costs more than
/// it saves. Measured at 12.8 k particles (levels of 12.6 k, 1.4 k and 170 rows): the second
/// level's sweeps on two threads save 20 % of its serial time, the third's would lose.
constexpr int ParallelEntries = 10000;

/// (A x)_i: the row's sum in the order of its entries, from 0, as Eigen's sparse product
/// forms it (so the fused sweeps below give Eigen's bits).
inline Real RowTimes(const int* outer, const int* inner, const Real* val, const Real* x, int i) {
    Real sum = 0;
    for (int k = outer[i]; k < outer[i + 1]; ++k) sum += val[k] * x[inner[k]];
    return sum;
}

/// out = x + invDiag .* (b - A x): one damped-Jacobi sweep in one pass over A (out != x).
void JacobiSweep(const Op& a, const AmgPreconditioner::Vector& invDiag,
                 const AmgPreconditioner::Vector& b, const AmgPreconditioner::Vector& x,
                 AmgPreconditioner::Vector& out) {
    const int n = static_cast<int>(a.rows());
    const int* outer = a.outerIndexPtr();
    const int* inner = a.innerIndexPtr();
    const Real* val = a.valuePtr();
    out.resize(n);
#pragma omp parallel for schedule(static) if (a.nonZeros() >= ParallelEntries)
    for (int i = 0; i < n; ++i)
        out[i] = x[i] + invDiag[i] * (b[i] - RowTimes(outer, inner, val, x.data(), i));
}

/// res = b - A x.
void Residual(const Op& a, const AmgPreconditioner::Vector& b, const AmgPreconditioner::Vector& x,
              AmgPreconditioner::Vector& res) {
    const int n = static_cast<int>(a.rows());
    const int* outer = a.outerIndexPtr();
    const int* inner = a.innerIndexPtr();
    const Real* val = a.valuePtr();
    res.resize(n);
#pragma omp parallel for schedule(static) if (a.nonZeros() >= ParallelEntries)
    for (int i = 0; i < n; ++i) res[i] = b[i] - RowTimes(outer, inner, val, x.data(), i);
}

/// out = m x (add: out += m x), row by row as Eigen's sparse product forms it (the same bits),
/// on several threads from ParallelEntries: Eigen ran the restriction and the prolongation on
/// one thread (their 12.8 k level took the same time on one thread and two). m is a level's P
/// or R, which Setup and Refresh build compressed.
void Times(const SpMat& m, const AmgPreconditioner::Vector& x, AmgPreconditioner::Vector& out,
           bool add) {
    eigen_assert(m.isCompressed());
    const int n = static_cast<int>(m.rows());
    const int* outer = m.outerIndexPtr();
    const int* inner = m.innerIndexPtr();
    const Real* val = m.valuePtr();
    if (!add) out.resize(n);
#pragma omp parallel for schedule(static) if (m.nonZeros() >= ParallelEntries)
    for (int i = 0; i < n; ++i) {
        const Real sum = RowTimes(outer, inner, val, x.data(), i);
        out[i] = add ? out[i] + sum : sum;
    }
}

}  // namespace

AmgPreconditioner::Vector AmgPreconditioner::Cycle(std::size_t l, const Vector& b) const {
    const Level& lv = levels[l];
    if (l + 1 == levels.size()) return coarse.solve(b);
    const Op a = Operator(l);
    // Pre-smoothing from x = 0 (two sweeps), coarse correction, post-smoothing (two sweeps),
    // each sweep one fused pass (the bits of x += D^-1 (b - A x) in Eigen's expressions).
    Vector x = lv.invDiag.cwiseProduct(b);
    Vector y, res, coarseRes;
    JacobiSweep(a, lv.invDiag, b, x, y);
    Residual(a, b, y, res);
    Times(lv.r, res, coarseRes, false);
    Times(lv.p, Cycle(l + 1, coarseRes), y, true);
    JacobiSweep(a, lv.invDiag, b, y, x);
    JacobiSweep(a, lv.invDiag, b, x, y);
    return y;
}

}  // namespace nigori

#include "amg_preconditioner.h"

#include <algorithm>
#include <cmath>

namespace nigori {
namespace {

constexpr Real Theta = 0.5;          ///< strength threshold relative to the row maximum
constexpr Real Omega = Real(2) / 3;  ///< Jacobi damping (smoother and prolongator)
constexpr int CoarsestSize = 200;    ///< solve directly below this many unknowns
constexpr int MaxLevels = 12;

/// Greedy aggregation; returns the aggregate of each row and the number of aggregates.
int Aggregate(const AmgPreconditioner::SpMat& a, std::vector<int>& agg) {
    const int n = static_cast<int>(a.rows());
    agg.assign(static_cast<std::size_t>(n), -1);
    std::vector<Real> rowMax(static_cast<std::size_t>(n), 0);
    for (int i = 0; i < n; ++i)
        for (AmgPreconditioner::SpMat::InnerIterator it(a, i); it; ++it)
            if (it.col() != i) rowMax[i] = std::max(rowMax[i], std::abs(it.value()));
    auto strong = [&](int i, const AmgPreconditioner::SpMat::InnerIterator& it) {
        return it.col() != i && std::abs(it.value()) >= Theta * rowMax[i];
    };
    int count = 0;
    // Pass 1: seeds whose strong neighbourhood is still free.
    for (int i = 0; i < n; ++i) {
        if (agg[i] >= 0) continue;
        bool free = true;
        for (AmgPreconditioner::SpMat::InnerIterator it(a, i); it && free; ++it)
            if (strong(i, it) && agg[it.col()] >= 0) free = false;
        if (!free) continue;
        agg[i] = count;
        for (AmgPreconditioner::SpMat::InnerIterator it(a, i); it; ++it)
            if (strong(i, it)) agg[it.col()] = count;
        ++count;
    }
    // Pass 2: join the aggregate of the strongest aggregated neighbour (or start one).
    std::vector<int> pass2(agg);
    for (int i = 0; i < n; ++i) {
        if (agg[i] >= 0) continue;
        Real best = -1;
        for (AmgPreconditioner::SpMat::InnerIterator it(a, i); it; ++it) {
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

/// C = A B (Gustavson, row by row with a dense accumulator; rows in parallel, columns of a
/// row sorted, so the result is independent of the thread count).
AmgPreconditioner::SpMat Multiply(const AmgPreconditioner::SpMat& a,
                                  const AmgPreconditioner::SpMat& b) {
    using SpMat = AmgPreconditioner::SpMat;
    const int rows = static_cast<int>(a.rows()), cols = static_cast<int>(b.cols());
    std::vector<std::vector<std::pair<int, Real>>> out(static_cast<std::size_t>(rows));
    const int* aOuter = a.outerIndexPtr();
    const int* aInner = a.innerIndexPtr();
    const Real* aVal = a.valuePtr();
    const int* bOuter = b.outerIndexPtr();
    const int* bInner = b.innerIndexPtr();
    const Real* bVal = b.valuePtr();
#pragma omp parallel
    {
        std::vector<Real> acc(static_cast<std::size_t>(cols), 0);
        std::vector<int> mark(static_cast<std::size_t>(cols), -1);
        std::vector<int> touched;
#pragma omp for schedule(static)
        for (int i = 0; i < rows; ++i) {
            touched.clear();
            for (int ka = aOuter[i]; ka < aOuter[i + 1]; ++ka) {
                const int j = aInner[ka];
                const Real av = aVal[ka];
                for (int kb = bOuter[j]; kb < bOuter[j + 1]; ++kb) {
                    const int c = bInner[kb];
                    if (mark[static_cast<std::size_t>(c)] != i) {
                        mark[static_cast<std::size_t>(c)] = i;
                        acc[static_cast<std::size_t>(c)] = 0;
                        touched.push_back(c);
                    }
                    acc[static_cast<std::size_t>(c)] += av * bVal[kb];
                }
            }
            std::sort(touched.begin(), touched.end());
            auto& row = out[static_cast<std::size_t>(i)];
            row.resize(touched.size());
            for (std::size_t k = 0; k < touched.size(); ++k)
                row[k] = {touched[k], acc[static_cast<std::size_t>(touched[k])]};
        }
    }
    std::vector<int> outer(static_cast<std::size_t>(rows) + 1, 0);
    for (int i = 0; i < rows; ++i)
        outer[static_cast<std::size_t>(i) + 1] =
            outer[static_cast<std::size_t>(i)] +
            static_cast<int>(out[static_cast<std::size_t>(i)].size());
    SpMat c(rows, cols);
    c.resizeNonZeros(outer.back());
    std::copy(outer.begin(), outer.end(), c.outerIndexPtr());
#pragma omp parallel for schedule(static)
    for (int i = 0; i < rows; ++i) {
        int at = outer[static_cast<std::size_t>(i)];
        for (const auto& [col, v] : out[static_cast<std::size_t>(i)]) {
            c.innerIndexPtr()[at] = col;
            c.valuePtr()[at] = v;
            ++at;
        }
    }
    return c;
}

}  // namespace

void AmgPreconditioner::Setup(SpMat a) {
    levels.clear();
    while (true) {
        Level lv;
        lv.a = std::move(a);
        const int n = static_cast<int>(lv.a.rows());
        lv.invDiag.resize(n);
        for (int i = 0; i < n; ++i) {
            const Real d = lv.a.coeff(i, i);
            lv.invDiag[i] = d != 0 ? Omega / d : 0;
        }
        if (n <= CoarsestSize || static_cast<int>(levels.size()) + 1 >= MaxLevels) {
            coarse.compute(Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>(lv.a));
            levels.push_back(std::move(lv));
            break;
        }
        std::vector<int> agg;
        const int nc = Aggregate(lv.a, agg);
        if (nc >= n) {  // no coarsening possible: stop here
            coarse.compute(Eigen::Matrix<Real, Eigen::Dynamic, Eigen::Dynamic>(lv.a));
            levels.push_back(std::move(lv));
            break;
        }
        // Smoothed prolongator P = (I - omega D^-1 A) P0, P0 the aggregate indicator: row i
        // holds, per aggregate J met in row i of A, delta_iJ - omega / a_ii sum_{j in J} a_ij.
        std::vector<int> outer(static_cast<std::size_t>(n) + 1, 0);
        std::vector<int> inner;
        std::vector<Real> val;
        inner.reserve(static_cast<std::size_t>(lv.a.nonZeros()));
        val.reserve(static_cast<std::size_t>(lv.a.nonZeros()));
        std::vector<std::pair<int, Real>> row;
        for (int i = 0; i < n; ++i) {
            row.clear();
            for (SpMat::InnerIterator it(lv.a, i); it; ++it) {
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
        a = Multiply(lv.r, Multiply(lv.a, lv.p));
        levels.push_back(std::move(lv));
    }
}

AmgPreconditioner::Vector AmgPreconditioner::Cycle(std::size_t l, const Vector& b) const {
    const Level& lv = levels[l];
    if (l + 1 == levels.size()) return coarse.solve(b);
    // Pre-smoothing from x = 0, then coarse correction, then post-smoothing.
    Vector x = lv.invDiag.cwiseProduct(b);
    Vector res = b - lv.a * x;
    x += lv.invDiag.cwiseProduct(res);
    res = b - lv.a * x;
    x += lv.p * Cycle(l + 1, Vector(lv.r * res));
    for (int s = 0; s < 2; ++s) {
        res = b - lv.a * x;
        x += lv.invDiag.cwiseProduct(res);
    }
    return x;
}

}  // namespace nigori

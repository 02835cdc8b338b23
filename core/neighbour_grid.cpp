#include "neighbour_grid.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace nigori {

namespace {

/// Cell c of `count` along an axis: wrapped when the axis is periodic, else clamped.
int Fold(Real c, int count, bool wraps) {
    if (wraps) {
        if (!std::isfinite(c)) return 0;
        const Real m = c - count * std::floor(c / count);
        return std::clamp(static_cast<int>(m), 0, count - 1);
    }
    return std::clamp(static_cast<int>(c), 0, count - 1);
}

}  // namespace

int NeighbourGrid::CellX(Real px) const {
    return Fold(std::floor((px - lower.x()) / cellSide.x()), nx, periodic.period.x() > 0);
}

int NeighbourGrid::CellY(Real py) const {
    return Fold(std::floor((py - lower.y()) / cellSide.y()), ny, periodic.period.y() > 0);
}

void NeighbourGrid::Bin(const std::vector<Vec2>& x, const std::vector<std::uint8_t>& binned,
                        const Vec2& lo, const Vec2& up, Real cell, const Periodicity& per) {
    const std::size_t n = x.size();
    periodic = per;
    Vec2 low = lo, high = up;
    // ceil((b - a) / side), at least 1, capped at 1e30, without overflowing for any box.
    const auto count = [](Real a, Real b, Real side) {
        const double half = 0.5 * static_cast<double>(b) - 0.5 * static_cast<double>(a);
        if (!(half <= 0.5e30 * static_cast<double>(side))) return 1e30;
        return std::max(1.0, std::ceil(2 * half / static_cast<double>(side)));
    };
    const auto cells = [&](const Vec2& a, const Vec2& b, Real side) {
        return count(a.x(), b.x(), side) * count(a.y(), b.y(), side);
    };
    if (!(cells(low, high, cell) <= MaxCells(n))) {
        // Far more cells than particles: only the particles' box matters.
        Vec2 pmin = Vec2::Constant(std::numeric_limits<Real>::max());
        Vec2 pmax = Vec2::Constant(std::numeric_limits<Real>::lowest());
        for (std::size_t i = 0; i < n; ++i) {
            if (!binned[i] || !x[i].allFinite()) continue;
            pmin = pmin.cwiseMin(x[i]);
            pmax = pmax.cwiseMax(x[i]);
        }
        if (pmin.x() <= pmax.x()) {
            low = pmin.cwiseMax(lo);
            high = pmax.cwiseMin(up).cwiseMax(low);
        }
        // A periodic axis keeps its box: its cells wrap around the period.
        if (per.period.x() > 0) low.x() = lo.x(), high.x() = up.x();
        if (per.period.y() > 0) low.y() = lo.y(), high.y() = up.y();
        const double ratio = cells(low, high, cell) / MaxCells(n);
        if (!(ratio <= 1)) cell *= static_cast<Real>(std::sqrt(ratio)) * Real(1.01);
    }
    lower = low;
    cellSide = Vec2(cell, cell);
    nx = static_cast<int>(std::min(count(low.x(), high.x(), cell), MaxCells(n)));
    ny = static_cast<int>(std::min(count(low.y(), high.y(), cell), std::floor(MaxCells(n) / nx)));
    // Along a periodic axis: whole cells of side >= cell that tile the period exactly, at most
    // MaxCells(n) in all (a period of 1e9 m gets longer cells along it).
    if (per.period.x() > 0) {
        const double cap = std::floor(MaxCells(n) / (per.period.y() > 0 ? 1 : ny));
        nx = std::max(1, static_cast<int>(std::min(std::floor(per.period.x() / cell), cap)));
        cellSide.x() = per.period.x() / nx;
    }
    if (per.period.y() > 0) {
        const double cap = std::floor(MaxCells(n) / nx);
        ny = std::max(1, static_cast<int>(std::min(std::floor(per.period.y() / cell), cap)));
        cellSide.y() = per.period.y() / ny;
    }
    cellOf.resize(n);
    cellStart.assign(static_cast<std::size_t>(nx) * ny + 1, 0);
#pragma omp parallel for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
        cellOf[i] = binned[i] ? CellY(x[i].y()) * nx + CellX(x[i].x()) : -1;
    }
    // Stable counting sort (serial: O(N), deterministic by construction).
    for (std::size_t i = 0; i < n; ++i) {
        if (cellOf[i] >= 0) ++cellStart[cellOf[i] + 1];
    }
    for (std::size_t c = 1; c < cellStart.size(); ++c) cellStart[c] += cellStart[c - 1];
    std::vector<std::int32_t> fill(cellStart.begin(), cellStart.end() - 1);
    sorted.resize(static_cast<std::size_t>(cellStart.back()));
    for (std::size_t i = 0; i < n; ++i) {
        if (cellOf[i] >= 0) sorted[fill[cellOf[i]]++] = static_cast<std::int32_t>(i);
    }
}

void NeighbourGrid::ListBuffer::Reserve(std::size_t used, std::size_t need) {
    if (need <= capacity) return;
    const std::size_t grown = std::max(need, 2 * capacity);
    auto bigger = std::make_unique_for_overwrite<std::int32_t[]>(grown);
    std::copy(data.get(), data.get() + used, bigger.get());
    data = std::move(bigger);
    capacity = grown;
}

void NeighbourGrid::BuildLists(const std::vector<Vec2>& x, const std::vector<std::uint8_t>& centre,
                               Real radius) {
    const std::size_t n = x.size();
    const Real r2 = radius * radius;
    offset.assign(n + 1, 0);
    const bool wrapX = periodic.period.x() > 0, wrapY = periodic.period.y() > 0;
    // The positions in cell order, so that a cell's candidates are read contiguously.
    sortedX.resize(sorted.size());
#pragma omp parallel for schedule(static)
    for (std::size_t k = 0; k < sorted.size(); ++k)
        sortedX[k] = x[static_cast<std::size_t>(sorted[k])];
    // Without a periodic axis, the three cells of a row are one run of `sorted`: each run is
    // tested in one loop without branches (the compiler vectorises it), in the same order as
    // cell by cell, so the lists are the same. Every candidate is written into room reserved
    // for the run, and only those within the radius are kept. Returns the count kept.
    auto scanRows = [&](std::size_t i, ListBuffer& buf, std::size_t used) {
        const int cx = cellOf[i] % nx, cy = cellOf[i] / nx;
        const Vec2 xi = x[i];
        const int x0 = std::max(cx - 1, 0), x1 = std::min(cx + 1, nx - 1);
        std::size_t count = 0;
        for (int yy = std::max(cy - 1, 0); yy <= std::min(cy + 1, ny - 1); ++yy) {
            const std::int32_t k0 = cellStart[yy * nx + x0], k1 = cellStart[yy * nx + x1 + 1];
            buf.Reserve(used + count, used + count + static_cast<std::size_t>(k1 - k0));
            std::int32_t* out = buf.data.get() + used;
            for (std::int32_t k = k0; k < k1; ++k) {
                const std::int32_t j = sorted[k];
                out[count] = j;
                count +=
                    ((sortedX[k] - xi).squaredNorm() < r2) & (static_cast<std::size_t>(j) != i);
            }
        }
        return count;
    };
    auto scan = [&](std::size_t i, auto&& emit) {
        const int cx = cellOf[i] % nx, cy = cellOf[i] / nx;
        const Vec2 xi = x[i];
        ForAround(cy, 1, ny, wrapY, [&](int yy) {
            ForAround(cx, 1, nx, wrapX, [&](int xx) {
                const int c = yy * nx + xx;
                for (std::int32_t k = cellStart[c]; k < cellStart[c + 1]; ++k) {
                    if (!(periodic.Separation(sortedX[static_cast<std::size_t>(k)], xi)
                              .squaredNorm() < r2))
                        continue;
                    const std::int32_t j = sorted[k];
                    if (static_cast<std::size_t>(j) != i) emit(j);
                }
            });
        });
    };
    // One pass: each thread scans one contiguous block of centres into a buffer of its own
    // (the lists of its centres in index order), then copies it into place after the prefix
    // sum; the lists are those of a serial scan whatever the number of threads.
#pragma omp parallel
    {
#pragma omp single
        blocks.resize(static_cast<std::size_t>(omp_get_num_threads()));
        const int teams = omp_get_num_threads(), t = omp_get_thread_num();
        const std::size_t i0 = n * static_cast<std::size_t>(t) / static_cast<std::size_t>(teams);
        const std::size_t i1 =
            n * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(teams);
        // The buffer is moved out while it grows: the threads' buffer headers sit side by side
        // in `blocks`, and a push_back on each thread's header in one cache line made the
        // scan no faster on two threads than on one (false sharing).
        ListBuffer buf = std::move(blocks[static_cast<std::size_t>(t)]);
        std::size_t used = 0;  // buf.data[0, used) holds the lists
        for (std::size_t i = i0; i < i1; ++i) {
            if (!centre[i] || cellOf[i] < 0) continue;
            if (!wrapX && !wrapY) {
                const std::size_t found = scanRows(i, buf, used);
                used += found;
                offset[i + 1] = static_cast<std::int64_t>(found);
                continue;
            }
            const std::size_t before = used;
            scan(i, [&](std::int32_t j) {
                buf.Reserve(used, used + 1);
                buf.data[used++] = j;
            });
            offset[i + 1] = static_cast<std::int64_t>(used - before);
        }
#pragma omp barrier
#pragma omp single
        {
            for (std::size_t i = 0; i < n; ++i) offset[i + 1] += offset[i];
            list.resize(static_cast<std::size_t>(offset[n]));
        }
        std::copy(buf.data.get(), buf.data.get() + used, list.begin() + offset[i0]);
        blocks[static_cast<std::size_t>(t)] = std::move(buf);
    }
}

void NeighbourGrid::Query(const std::vector<Vec2>& x, const Vec2& y, Real radius,
                          std::vector<std::int32_t>& out) const {
    out.clear();
    const int cx = CellX(y.x()), cy = CellY(y.y());
    const int reachX = std::max(1, static_cast<int>(std::ceil(radius / cellSide.x())));
    const int reachY = std::max(1, static_cast<int>(std::ceil(radius / cellSide.y())));
    const bool wrapX = periodic.period.x() > 0, wrapY = periodic.period.y() > 0;
    ForAround(cy, reachY, ny, wrapY, [&](int yy) {
        ForAround(cx, reachX, nx, wrapX, [&](int xx) {
            const int c = yy * nx + xx;
            for (std::int32_t k = cellStart[c]; k < cellStart[c + 1]; ++k) {
                const std::int32_t j = sorted[k];
                if (periodic.Separation(x[j], y).squaredNorm() < radius * radius) out.push_back(j);
            }
        });
    });
    std::sort(out.begin(), out.end());
}

}  // namespace nigori

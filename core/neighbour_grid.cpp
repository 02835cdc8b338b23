#include "neighbour_grid.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace nigori {

int NeighbourGrid::CellX(Real px) const {
    const int c = static_cast<int>(std::floor((px - lower.x()) / cellSize));
    return std::clamp(c, 0, nx - 1);
}

int NeighbourGrid::CellY(Real py) const {
    const int c = static_cast<int>(std::floor((py - lower.y()) / cellSize));
    return std::clamp(c, 0, ny - 1);
}

void NeighbourGrid::Bin(const std::vector<Vec2>& x, const std::vector<std::uint8_t>& binned,
                        const Vec2& lo, const Vec2& up, Real cell) {
    const std::size_t n = x.size();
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
        const double ratio = cells(low, high, cell) / MaxCells(n);
        if (!(ratio <= 1)) cell *= static_cast<Real>(std::sqrt(ratio)) * Real(1.01);
    }
    lower = low;
    cellSize = cell;
    nx = static_cast<int>(std::min(count(low.x(), high.x(), cell), MaxCells(n)));
    ny = static_cast<int>(std::min(count(low.y(), high.y(), cell), std::floor(MaxCells(n) / nx)));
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

void NeighbourGrid::BuildLists(const std::vector<Vec2>& x, const std::vector<std::uint8_t>& centre,
                               Real radius) {
    const std::size_t n = x.size();
    const Real r2 = radius * radius;
    offset.assign(n + 1, 0);
    auto scan = [&](std::size_t i, auto&& emit) {
        const int cx = cellOf[i] % nx, cy = cellOf[i] / nx;
        const Vec2 xi = x[i];
        for (int dy = -1; dy <= 1; ++dy) {
            const int yy = cy + dy;
            if (yy < 0 || yy >= ny) continue;
            for (int dx = -1; dx <= 1; ++dx) {
                const int xx = cx + dx;
                if (xx < 0 || xx >= nx) continue;
                const int c = yy * nx + xx;
                for (std::int32_t k = cellStart[c]; k < cellStart[c + 1]; ++k) {
                    const std::int32_t j = sorted[k];
                    if (static_cast<std::size_t>(j) == i) continue;
                    if ((x[j] - xi).squaredNorm() < r2) emit(j);
                }
            }
        }
    };
#pragma omp parallel for schedule(dynamic, 256)
    for (std::size_t i = 0; i < n; ++i) {
        if (!centre[i] || cellOf[i] < 0) continue;
        std::int64_t count = 0;
        scan(i, [&](std::int32_t) { ++count; });
        offset[i + 1] = count;
    }
    for (std::size_t i = 0; i < n; ++i) offset[i + 1] += offset[i];
    list.resize(static_cast<std::size_t>(offset[n]));
#pragma omp parallel for schedule(dynamic, 256)
    for (std::size_t i = 0; i < n; ++i) {
        if (!centre[i] || cellOf[i] < 0) continue;
        std::int64_t at = offset[i];
        scan(i, [&](std::int32_t j) { list[static_cast<std::size_t>(at++)] = j; });
    }
}

void NeighbourGrid::Query(const std::vector<Vec2>& x, const Vec2& y, Real radius,
                          std::vector<std::int32_t>& out) const {
    out.clear();
    const int cx = CellX(y.x()), cy = CellY(y.y());
    const int reach = std::max(1, static_cast<int>(std::ceil(radius / cellSize)));
    for (int yy = std::max(0, cy - reach); yy <= std::min(ny - 1, cy + reach); ++yy) {
        for (int xx = std::max(0, cx - reach); xx <= std::min(nx - 1, cx + reach); ++xx) {
            const int c = yy * nx + xx;
            for (std::int32_t k = cellStart[c]; k < cellStart[c + 1]; ++k) {
                const std::int32_t j = sorted[k];
                if ((x[j] - y).squaredNorm() < radius * radius) out.push_back(j);
            }
        }
    }
    std::sort(out.begin(), out.end());
}

}  // namespace nigori

#pragma once
/// Periodic boundaries (issue 17 item 3): the minimum-image separation of two points, and the
/// positions view every pair operator reads.
#include <cmath>
#include <cstddef>

#include "base.h"

namespace nigori {

/// The periods of a domain (m): 0 along an axis that is not periodic.
struct Periodicity {
    Vec2 period{0, 0};

    bool Any() const { return period.x() > 0 || period.y() > 0; }

    /// a - b, with each periodic component taken to its nearest image (|d| <= period / 2).
    /// Along an axis that is not periodic this is the plain difference, bit for bit. One
    /// period at most is taken off: the points of a step lie within half a period of
    /// [lower, upper) (fluid is wrapped every step), so |a - b| < 1.5 period. A compare and a
    /// subtraction, not a division: the pair loops run it for every pair.
    Vec2 Separation(const Vec2& a, const Vec2& b) const {
        Vec2 d = a - b;
        if (period.x() > 0 && std::abs(d.x()) > Real(0.5) * period.x())
            d.x() -= std::copysign(period.x(), d.x());
        if (period.y() > 0 && std::abs(d.y()) > Real(0.5) * period.y())
            d.y() -= std::copysign(period.y(), d.y());
        return d;
    }
};

/// Positions (m) and the periodicity their pairs are measured with.
struct Points {
    const Vec2* x = nullptr;
    Periodicity periodic;

    /// r_ji = x_j - x_i (nearest image).
    Vec2 Rji(std::size_t j, std::size_t i) const { return periodic.Separation(x[j], x[i]); }
    /// |x_j - x_i| (nearest image).
    Real Distance(std::size_t j, std::size_t i) const { return Rji(j, i).norm(); }
};

}  // namespace nigori

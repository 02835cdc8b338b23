#pragma once
/// Cell-linked list and compressed neighbour lists.
///
/// Design: every particle is binned into square cells of side >= radius with a stable
/// counting sort (ties keep index order), then each "centre" particle scans the 3x3 cells
/// around it. Lists are built in two passes (count, prefix sum, fill) so the result -- and
/// its order -- does not depend on the number of OpenMP threads.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "base.h"
#include "periodic.h"

namespace nigori {

class NeighbourGrid {
  public:
    /// Bin the positions with binned[i] != 0 into cells of side `cell` covering
    /// [lower, upper]; positions outside are clamped into the border cells. Particles not
    /// binned are never anyone's neighbour. A box of more than MaxCells(n) cells (a domain of
    /// +-1e300 m) is clipped to the binned particles' bounding box, with larger cells if that
    /// too is too big, so that the search stays linear (issue 15 item 8). Along a periodic
    /// axis the box is [lower, upper) with period upper - lower (periodic.period must equal
    /// it): cells wrap around, positions outside are binned at their image inside, and pairs
    /// are found at their nearest image.
    void Bin(const std::vector<Vec2>& x, const std::vector<std::uint8_t>& binned, const Vec2& lower,
             const Vec2& upper, Real cell, const Periodicity& periodic = {});

    /// Build the neighbour lists (excluding self) of the particles i with centre[i] != 0,
    /// containing every particle j with |x_i - x_j| < radius (radius <= cell of Bin()).
    void BuildLists(const std::vector<Vec2>& x, const std::vector<std::uint8_t>& centre,
                    Real radius);

    /// Neighbours of i: indices [Begin(i), End(i)) into List().
    std::int64_t Begin(std::size_t i) const { return offset[i]; }
    std::int64_t End(std::size_t i) const { return offset[i + 1]; }
    const std::int32_t* Data() const { return list.data(); }
    std::size_t TotalPairs() const { return list.size(); }
    /// Cells of the last Bin() (nx * ny).
    std::size_t NumCells() const { return static_cast<std::size_t>(nx) * ny; }
    /// The most cells Bin() makes for n particles.
    static double MaxCells(std::size_t n) { return std::max(4194304.0, 16.0 * n); }

    /// The periodicity of the last Bin(): pairs of the lists are at their nearest image.
    const Periodicity& Periodic() const { return periodic; }
    /// Positions x viewed with this grid's periodicity (what the pair operators read).
    Points View(const std::vector<Vec2>& x) const { return Points{x.data(), periodic}; }

    /// Every particle j within radius of point y (any type), in deterministic order.
    void Query(const std::vector<Vec2>& x, const Vec2& y, Real radius,
               std::vector<std::int32_t>& out) const;

  private:
    int CellX(Real px) const;
    int CellY(Real py) const;
    /// visit(cc) for the distinct columns (rows) cc within `reach` cells of column (row) c of
    /// `count`, in increasing offset order; wrapped along a periodic axis, else clipped.
    template <class Visit>
    static void ForAround(int c, int reach, int count, bool wraps, Visit&& visit) {
        if (wraps && 2 * reach + 1 >= count) {
            for (int cc = 0; cc < count; ++cc) visit(cc);
            return;
        }
        for (int d = -reach; d <= reach; ++d) {
            const int cc = wraps ? (c + d + count) % count : c + d;
            if (cc >= 0 && cc < count) visit(cc);
        }
    }

    Vec2 lower{0, 0};
    Vec2 cellSide{1, 1};  ///< m; square (the bin size) except along a periodic axis
    int nx = 1, ny = 1;
    Periodicity periodic;
    std::vector<std::int32_t> cellStart;  ///< size nx*ny+1
    std::vector<std::int32_t> sorted;     ///< particle indices ordered by cell
    std::vector<Vec2> sortedX;            ///< BuildLists: their positions, in that order
    std::vector<std::int32_t> cellOf;     ///< cell index of each particle
    std::vector<std::int64_t> offset;     ///< size N+1
    std::vector<std::int32_t> list;
    /// A thread's list buffer in BuildLists: room beyond what is written stays untouched (not
    /// resident), unlike a std::vector's resize, which at 1 M particles cost 0.1 kB a particle.
    struct ListBuffer {
        std::unique_ptr<std::int32_t[]> data;
        std::size_t capacity = 0;
        /// Room for `need` entries, keeping the first `used`.
        void Reserve(std::size_t used, std::size_t need);
    };
    std::vector<ListBuffer> blocks;  ///< BuildLists: one list buffer a thread
};

}  // namespace nigori

#pragma once
/// What the physics stages outside the flow core (turbulence, sediment) read: settings,
/// kernel, the step's neighbour lists and the lattice constants.
#include <cstdint>

#include "kernel.h"
#include "neighbour_grid.h"
#include "particles.h"
#include "settings.h"

namespace nigori {

inline bool IsFluidType(std::uint8_t t) {
    return t == static_cast<std::uint8_t>(ParticleType::Fluid);
}
inline bool IsWallType(std::uint8_t t) {
    return t == static_cast<std::uint8_t>(ParticleType::Wall);
}
inline bool IsDummyType(std::uint8_t t) {
    return t == static_cast<std::uint8_t>(ParticleType::Dummy);
}
inline bool IsInflowType(std::uint8_t t) {
    return t == static_cast<std::uint8_t>(ParticleType::Inflow);
}
/// Fluid or wall: takes part in the PPE, gradients, viscosity and DS.
inline bool IsSolvedType(std::uint8_t t) { return IsFluidType(t) || IsWallType(t); }
/// Wall, dummy or inlet buffer: a boundary particle whose pressure is extrapolated from the
/// fluid (pressure.wall = "extrapolated", isph.md §3.3).
inline bool IsBoundaryType(std::uint8_t t) {
    return IsWallType(t) || IsDummyType(t) || IsInflowType(t);
}

struct StageContext {
    const SimulationSettings& settings;
    const WendlandKernel& kernel;
    const NeighbourGrid& grid;  ///< lists valid at r^n and r^{n+1} (radius r_e + skin)
    Real d0 = 0;                ///< m, lattice spacing; particle volume V0 = d0^2
    Real detM0 = 0;             ///< det of the GC moment matrix on the lattice (isph.md §9.5)
    /// m/s, the fastest fluid particle (or inlet) at the step's start, as the CFL rule saw it
    /// (0 outside Simulation::Step); FeedbackTimeScale's speed.
    Real speed = 0;

    /// a - b at the nearest periodic image of the step's lists (plain a - b if not periodic).
    Vec2 Sep(const Vec2& a, const Vec2& b) const { return grid.Periodic().Separation(a, b); }
};

}  // namespace nigori

#pragma once
/// What went wrong in a step, as bits; each says what to change.
#include <cstdint>
#include <string>

namespace nigori {

enum StepStatusBits : std::uint32_t {
    StepOk = 0,
    /// CG hit pressure.max_iterations before pressure.tolerance: raise the cap, use
    /// pressure.preconditioner = "amg", or lower time.cfl.
    PressureNotConverged = 1u << 0,
    /// A position, velocity or pressure became NaN/Inf: lower time.cfl or time.max_dt.
    NonFinite = 1u << 1,
    /// dt fell below time.min_dt: the flow is too violent for this resolution.
    TimeStepTooSmall = 1u << 2,
    /// Every fluid particle has left the domain (the step before blew up): lower time.cfl or
    /// time.max_dt.
    FluidLost = 1u << 3,
};

/// The bits after which a run cannot go on (the state is lost); the others are warnings.
inline constexpr std::uint32_t FatalStepStatus = NonFinite | TimeStepTooSmall | FluidLost;

using StepStatus = std::uint32_t;

/// Human-readable list of the bits set, with the advice above.
std::string DescribeStepStatus(StepStatus s);

}  // namespace nigori

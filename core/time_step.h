#pragma once
/// Time-step limits shared by the stages (isph.md §13).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "kernel.h"
#include "settings.h"

namespace nigori {

/// Which limit set a step's size (the run log counts them: Simulation::StepLimits).
enum class StepLimit : int {
    MaxDt,          ///< time.max_dt
    Cfl,            ///< time.cfl d0 / max|u| (an inlet's entry speed counts)
    GravityStart,   ///< sqrt(2 cfl d0 / g), the start from rest
    GravityNumber,  ///< time.gravity_number sqrt(d0 / g), the still surface
    Diffusion,      ///< viscous_number h^2 / (nu + max nu_t)
    Sediment,       ///< the sediment's diffusion limit
    Stop,           ///< cut to under half its limit to land on an output or the end
    Count
};

constexpr const char* StepLimitName(StepLimit l) {
    constexpr const char* names[] = {"max_dt",    "cfl",      "gravity_start", "gravity_number",
                                     "diffusion", "sediment", "stop"};
    return names[static_cast<int>(l)];
}

/// Steps and simulated seconds per limit that set them.
struct StepLimitCounts {
    std::array<std::int64_t, static_cast<int>(StepLimit::Count)> steps{};
    std::array<double, static_cast<int>(StepLimit::Count)> seconds{};
    void Add(StepLimit l, double dt) {
        ++steps[static_cast<std::size_t>(l)];
        seconds[static_cast<std::size_t>(l)] += dt;
    }
};

/// s, the explicit diffusion limit viscous_number h^2 / D for a diffusivity D (m^2/s);
/// +inf (no limit) for D <= 0.
inline Real DiffusionTimeStep(const TimeSettings& t, const WendlandKernel& k, Real diffusivity) {
    return diffusivity > 0 ? t.viscousNumber * k.H() * k.H() / diffusivity
                           : std::numeric_limits<Real>::infinity();
}

/// s, dt evened out towards a stop dtCap (s) away (0: none): the stop itself if it is within
/// dt, else the stop split into the fewest equal steps no longer than dt. Every step up to a
/// stop then has the same length, within a few per cent of dt: the 1/dt and 1/dt^2 terms of
/// the source (HS at r*, ECS, density relaxation) and DS kick the flow wherever the step
/// changes, and the old rule (the last two steps halved) put a kick into every output. In a
/// still tank it left max|u| = 4.4e-3 m/s at the output times against 2.7e-5 m/s with equal
/// steps (docs/research/b8-lock-exchange).
inline Real EvenOut(Real dt, Real dtCap) {
    if (!(dtCap > 0)) return dt;
    if (dtCap <= dt) return dtCap;
    // 1e-9: a stop that is a whole number of steps away (up to rounding) takes that number.
    const Real steps = std::ceil(dtCap / dt - Real(1e-9));
    return dtCap / steps;
}

/// s, the time scale tau of a feedback (FeedbackTime): dt for Step; for Fixed the step of a
/// still fluid, min(time.max_dt, time.gravity_number sqrt(d0 / |g|)); for Flow also at most
/// scheme.feedback_cfl d0 / speed (speed: m/s, the fastest fluid particle at the step's
/// start, StageContext::speed); never below dt.
inline Real FeedbackTimeScale(const SimulationSettings& s, FeedbackTime mode, Real d0, Real dt,
                              Real speed = 0) {
    if (mode == FeedbackTime::Step) return dt;
    Real tau = s.time.maxDt;
    const Real g = s.fluid.gravity.norm();
    if (g > 0) tau = std::min(tau, s.time.gravityNumber * std::sqrt(d0 / g));
    if (mode == FeedbackTime::Flow && speed > 0)
        tau = std::min(tau, s.scheme.feedbackCfl * d0 / speed);
    return std::max(tau, dt);
}

}  // namespace nigori

#pragma once
/// Stepping a simulation to a time, shared by the tests.
#include "core/simulation.h"

namespace nigori::testing {

/// Steps sim to time t, landing on it; false at the first step that is not StepOk (the run
/// then stands at that step).
inline bool StepTo(Simulation& sim, Real t) {
    while (sim.Time() < t - 1e-9)
        if (sim.Step(t - sim.Time()) != StepOk) return false;
    return true;
}

}  // namespace nigori::testing

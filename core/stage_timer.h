#pragma once
/// Named stages of the time step, each timed with a scoped timer.
#include <array>
#include <chrono>

namespace nigori {

enum class Stage : int {
    Neighbours,   ///< cell sort + neighbour lists
    Diagnostics,  ///< level-n number density, HS rate, ECS terms
    Predict,      ///< viscosity + gravity prediction, free surface at r*
    PpeAssembly,  ///< HS/ECS source and HL matrix
    PpeSolve,     ///< preconditioned CG
    Correct,      ///< GC pressure gradient, velocity/position correction
    Stabilise,    ///< DS and wall guard
    Turbulence,   ///< k-epsilon: velocity gradient, production, transport, wall functions
    Sediment,     ///< settling, diffusion, deposition, pick-up, mixture density
    Count
};

constexpr const char* StageName(Stage s) {
    constexpr const char* names[] = {"neighbours",   "diagnostics", "predict",
                                     "ppe_assembly", "ppe_solve",   "correct",
                                     "stabilise",    "turbulence",  "sediment"};
    return names[static_cast<int>(s)];
}

/// Accumulated wall-clock seconds per stage.
struct StageTimers {
    std::array<double, static_cast<int>(Stage::Count)> seconds{};
    /// The stage last begun (Count before any): the one an exception or a failure came from
    /// when it escapes a step.
    Stage begun = Stage::Count;
    void Reset() { seconds.fill(0.0); }
};

class StageTimer {
  public:
    StageTimer(StageTimers& t, Stage s)
        : timers(t), stage(s), start(std::chrono::steady_clock::now()) {
        timers.begun = s;
    }
    ~StageTimer() {
        timers.seconds[static_cast<int>(stage)] +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    StageTimer(const StageTimer&) = delete;
    StageTimer& operator=(const StageTimer&) = delete;

  private:
    StageTimers& timers;
    Stage stage;
    std::chrono::steady_clock::time_point start;
};

}  // namespace nigori

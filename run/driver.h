#pragma once
/// The driver loop of every front end: steps a simulation along the step schedule, calls the
/// outputs after every step, stops at the end time, after a number of steps, on an interrupt,
/// or on a failed step. What to print is the caller's (observer); no files here.
#include <cstdint>
#include <functional>
#include <limits>
#include <string>

#include "run/outputs.h"
#include "run/schedule.h"

namespace nigori {

struct DriveLimits {
    double tEnd = std::numeric_limits<double>::infinity();  ///< s; infinite: no end
    std::int64_t maxSteps = -1;                             ///< < 0: no limit
    /// Polled before every step: true stops the run there (Ctrl-C, SIGTERM). May be empty.
    std::function<bool()> interrupted;
    /// Polled before every step after the end check: true ends the run there as if its end
    /// time were reached (e.g. --stop-at-front). May be empty.
    std::function<bool()> stopHere;
};

struct DriveResult {
    std::int64_t steps = 0;
    double t0 = 0, t1 = 0;          ///< s
    double stepSeconds = 0;         ///< wall time inside Simulation::Step
    double fluidParticleSteps = 0;  ///< sum over steps of the fluid particle count
    std::int64_t notConverged = 0;  ///< steps whose pressure solve did not converge
    bool interrupted = false;
    bool failed = false;          ///< a step gave non-finite values or a too-small dt
    StepStatus failure = StepOk;  ///< that step's status
    /// A step threw (std::bad_alloc, ...): what, with the stage; the state is then that of an
    /// unfinished step and no output is written of it. failed is set too.
    std::string error;
};

/// Called after every step with its status (before the outputs when it failed).
using StepObserver = std::function<void(const Simulation&, StepStatus)>;

/// Steps run.sim from its time until a limit; the steps land on schedule's times and on
/// limits.tEnd. After every step the outputs' AfterStep; at the end their Finish (not after
/// a failed step: their Failed; not after a step that threw). The outputs' Start is the caller's (a
/// resumed run has none).
DriveResult Drive(RunContext& run, StepSchedule& schedule,
                  std::vector<std::unique_ptr<Output>>& outputs, const DriveLimits& limits,
                  const StepObserver& observe = {});

}  // namespace nigori

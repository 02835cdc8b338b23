#include "run/driver.h"

#include <fmt/format.h>
#include <omp.h>

#include <chrono>
#include <cmath>
#include <new>

#include "run/thread_governor.h"

namespace nigori {

DriveResult Drive(RunContext& run, StepSchedule& schedule,
                  std::vector<std::unique_ptr<Output>>& outputs, const DriveLimits& limits,
                  const StepObserver& observe) {
    using Clock = std::chrono::steady_clock;
    Simulation& sim = run.sim;
    DriveResult r;
    r.t0 = sim.Time();
    const auto interrupted = [&] { return limits.interrupted && limits.interrupted(); };
    ThreadGovernor threads(omp_get_max_threads(), omp_get_num_procs());
    // An interrupt ends the run at the next restart point (Simulation::AtRestartPoint, at
    // most pressure.amg_reuse - 1 steps on), where its checkpoint continues bit for bit.
    while (!interrupted() || !sim.AtRestartPoint()) {
        const double t = sim.Time();
        if (limits.maxSteps >= 0 && r.steps >= limits.maxSteps) break;
        if (std::isfinite(limits.tEnd) && schedule.Tol().Reached(t, limits.tEnd)) break;
        if (limits.stopHere && limits.stopHere()) break;
        const double target = schedule.Next(limits.tEnd);
        const std::int64_t before = sim.StepCount();
        threads.BeforeStep();
        const auto started = Clock::now();
        StepStatus status = StepOk;
        try {
            status = sim.Step(std::isfinite(target) ? static_cast<Real>(target - t) : 0);
        } catch (const std::exception& e) {  // std::bad_alloc above all (issue 15 item 6)
            const Stage stage = sim.Timers().begun;
            const bool memory = dynamic_cast<const std::bad_alloc*>(&e) != nullptr;
            r.failed = true;
            r.error = fmt::format("{} in stage {} of step {} (t = {} s)",
                                  memory ? std::string("out of memory") : std::string(e.what()),
                                  stage == Stage::Count ? "time_step" : StageName(stage),
                                  sim.StepCount() + 1, sim.Time());
            break;
        }
        r.stepSeconds += std::chrono::duration<double>(Clock::now() - started).count();
        if (sim.StepCount() > before) {
            ++r.steps;
            r.fluidParticleSteps += sim.NumFluid();
        }
        if ((status & FatalStepStatus) != 0) {
            r.failed = true;
            r.failure = status;
            if (observe) observe(sim, status);
            for (auto& o : outputs) o->Failed(run);
            break;
        }
        if ((status & PressureNotConverged) != 0) ++r.notConverged;
        for (auto& o : outputs) o->AfterStep(run);
        schedule.Advance(sim.Time());
        if (observe) observe(sim, status);
    }
    r.interrupted = !r.failed && interrupted();
    if (!r.failed)
        for (auto& o : outputs) o->Finish(run, r.interrupted);
    r.t1 = sim.Time();
    return r;
}

}  // namespace nigori

#pragma once
/// The step schedule of a run: the times its steps land on (every output time of fields,
/// diagnostics and frames, and the end). Steps are capped to reach them exactly; the schedule
/// is a function of the simulated time and the settings alone, so a resumed run, a branch and
/// a run driven from `nigori shell` step exactly as an uninterrupted `nigori run`.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "case/case.h"

namespace nigori {

/// The tolerance within which an output time counts as reached (a rounding-sized remainder is
/// not worth a step; Simulation accepts capped steps below time.min_dt, so any larger one is
/// taken). It depends on the target time and the settings only, never on where the run
/// started, so a resumed run takes the same decisions as the uninterrupted one.
class Tolerance {
  public:
    explicit Tolerance(const Case& c) {
        double scale = static_cast<double>(c.sim.time.end);
        for (const double every : {static_cast<double>(c.output.fieldEvery),
                                   static_cast<double>(c.output.diagnosticsEvery),
                                   static_cast<double>(c.output.frameEvery)}) {
            if (every > 0) scale = std::min(scale, every);
        }
        absolute = 1e-9 * scale;
    }
    double operator()(double target) const {
        return std::max(absolute, 16 * std::numeric_limits<double>::epsilon() *
                                      std::max(1.0, std::abs(target)));
    }
    /// Whether time t has reached target.
    bool Reached(double t, double target) const { return t >= target - (*this)(target); }

  private:
    double absolute = 0;
};

/// Output times every * k, k = 1, 2, ...; every <= 0 means none.
class OutputClock {
  public:
    OutputClock(double every_, double t, const Tolerance& tol_) : every(every_), tol(tol_) {
        Advance(t);
    }
    double Every() const { return every; }
    double Next() const {
        return every > 0 ? static_cast<double>(k) * every : std::numeric_limits<double>::infinity();
    }
    bool Due(double t) const { return every > 0 && tol.Reached(t, Next()); }
    /// Sets k to the smallest k >= 1 whose time t has not reached: a function of t alone, so
    /// a run resumed at t continues the schedule of the run it came from.
    void Advance(double t) {
        if (every <= 0) return;
        auto m = std::max<std::int64_t>(1, static_cast<std::int64_t>(std::floor(t / every)));
        while (m > 1 && !tol.Reached(t, static_cast<double>(m - 1) * every)) --m;
        while (tol.Reached(t, static_cast<double>(m) * every)) ++m;
        k = m;
    }
    /// Advance(t) if t reached the next time; returns whether it did.
    bool Tick(double t) {
        if (!Due(t)) return false;
        Advance(t);
        return true;
    }

  private:
    double every;
    Tolerance tol;
    std::int64_t k = 1;
};

/// The landing times of a case from time t on: output.field_every, output.diagnostics_every,
/// output.frame_every. Checkpoints never shorten a step (they are taken after the first step
/// that reaches their time and leaves a restart point, CheckpointOutput), so their settings do
/// not change the trajectory.
class StepSchedule {
  public:
    StepSchedule(const Case& c, double t)
        : tol(c),
          fields(c.output.fieldEvery, t, tol),
          diagnostics(c.output.diagnosticsEvery, t, tol),
          frames(c.output.frameEvery, t, tol) {}
    const Tolerance& Tol() const { return tol; }
    /// The next landing time, or tEnd if that comes first (s; infinite: none). A tEnd within
    /// the tolerance of that output time is the output time, as the clock writes it (k * every:
    /// 6 * 0.05 is 0.30000000000000004), so a run stopped there (--until 0.3) lands where the
    /// uninterrupted run does and its resumption continues bit for bit.
    double Next(double tEnd) const {
        const double out = std::min({fields.Next(), diagnostics.Next(), frames.Next()});
        if (std::isfinite(out) && std::isfinite(tEnd) && std::abs(tEnd - out) <= tol(out))
            return out;
        return std::min(tEnd, out);
    }
    /// After a step ending at t.
    void Advance(double t) {
        fields.Tick(t);
        diagnostics.Tick(t);
        frames.Tick(t);
    }

  private:
    Tolerance tol;
    OutputClock fields, diagnostics, frames;
};

}  // namespace nigori

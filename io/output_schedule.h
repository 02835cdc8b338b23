#pragma once
/// The times a run's steps land on: every output time of fields, diagnostics and frames (and
/// the end). Steps are capped to reach them exactly; the schedule is a function of the
/// simulated time and the settings alone, so a resumed run, a branch and a run driven from
/// `nigori shell` step exactly as an uninterrupted `nigori run`.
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

  private:
    double every;
    Tolerance tol;
    std::int64_t k = 1;
};

}  // namespace nigori

#pragma once
/// OUT/front.csv: the density-current front against time (turbidity.md §4.3).
#include <cstdio>
#include <string>

#include "core/simulation.h"

namespace nigori {

/// Writes `time,t_f,x_front` rows: x_front (m) is the first current_front probe, t_f (s) the
/// time since that front reached diagnostics.front_reference_x (the end of the first step
/// at or past it, SimulationCounters::frontPassTime); t_f is empty before that, x_front
/// while there is no current (no particle qualifies). Flushed
/// after every row.
class FrontWriter {
  public:
    /// Creates (truncates) the file, or with append keeps the header and the rows with
    /// time <= keepUpTo (s) and appends after them; throws std::runtime_error if it cannot.
    FrontWriter(std::string path, bool append, double keepUpTo);
    ~FrontWriter();
    FrontWriter(const FrontWriter&) = delete;
    FrontWriter& operator=(const FrontWriter&) = delete;

    /// The row of d (its first current_front probe is found by the settings' probe order).
    void Write(const Simulation& sim, const Diagnostics& d);
    /// The row of d with probe k and the front-passage time passed (s; < 0: not yet) it had.
    void Write(const Diagnostics& d, int k, Real passed);
    const std::string& Path() const { return path; }

    /// Index of the first current_front probe in s.probes, or -1.
    static int ProbeIndex(const SimulationSettings& s);

  private:
    std::string path;
    std::FILE* file = nullptr;
};

}  // namespace nigori

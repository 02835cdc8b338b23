#pragma once
/// diagnostics.csv: one row of Diagnostics per call, flushed at once so a running or crashed
/// run can be inspected.
#include <cstdio>
#include <string>
#include <vector>

#include "core/simulation.h"

namespace nigori {

/// CSV with the header
/// `time,step,dt,n_fluid,ppe_iterations,ppe_residual,max_density_error,kinetic_energy,
/// fluid_volume,<probe names...>`, the probe columns taken from the first row. Floating-point
/// values are written in the shortest form that reads back to the same bits.
class DiagnosticsWriter {
  public:
    /// Creates (truncates) the file; throws std::runtime_error if it cannot be opened.
    explicit DiagnosticsWriter(std::string path);
    ~DiagnosticsWriter();
    DiagnosticsWriter(const DiagnosticsWriter&) = delete;
    DiagnosticsWriter& operator=(const DiagnosticsWriter&) = delete;

    /// Append one row (the header first, before the first row). Throws std::runtime_error if
    /// the probe names differ from the first row's or the write fails.
    void Write(const Diagnostics& d);

    const std::string& Path() const { return path; }

    /// Header line (without newline) for a row's probe names.
    static std::string Header(const Diagnostics& d);
    /// Data line (without newline).
    static std::string Row(const Diagnostics& d);

  private:
    std::string path;
    std::FILE* file = nullptr;
    bool headerWritten = false;
    std::vector<std::string> probeNames;
};

}  // namespace nigori

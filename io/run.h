#pragma once
/// The run driver behind `nigori run`: output directory, logging, the stepping loop with
/// field and diagnostics output, progress and the final summary. It only calls the
/// Simulation API (no physics here).
#include <string>

#include "case/case.h"

namespace nigori {

struct RunOptions {
    std::string outDir;  ///< output directory (required; the CLI resolves -o / output.dir)
    double until = -1;   ///< s, stop time; < 0 means the case's time.end
    int threads = 0;     ///< OpenMP threads; 0 keeps the OpenMP default
    bool quiet = false;  ///< console: warnings only, no progress
};

/// Run a case to the end (or opt.until) and write into opt.outDir:
///   case.resolved.toml  every setting, defaults included (ResolvedToml)
///   run.log             the full log
///   diagnostics.csv     one row at t = 0, every output.diagnostics_every and at the end
///   fields/fields_<step>.h5 + fields/fields.xmf   snapshots at t = 0, every
///                       output.field_every and at the end (open fields.xmf in ParaView)
/// Earlier fields_*.h5 files in OUT/fields are removed first. Steps are capped so that they
/// land on the output times.
/// Returns the process exit code: 0 done; 1 setup or I/O error; 2 the simulation stopped
/// (non-finite values or a too-small time step; a last field file is written); 130 interrupted
/// by SIGINT (after writing the current state).
int RunCase(const Case& c, const RunOptions& opt);

}  // namespace nigori

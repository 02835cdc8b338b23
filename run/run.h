#pragma once
/// The commands behind `nigori run`, `nigori resume` and `nigori branch`: output directory,
/// logging, progress and the final summary, over the run layer (start.h, outputs.h,
/// driver.h). It only calls the Simulation API (no physics here).
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "case/case.h"

namespace nigori {

/// Process exit codes of the run commands.
inline constexpr int ExitOk = 0;             ///< done
inline constexpr int ExitError = 1;          ///< invalid input, refused, or an I/O error
inline constexpr int ExitStopped = 2;        ///< the simulation stopped (non-finite, dt too small)
inline constexpr int ExitInterrupted = 130;  ///< SIGINT or SIGTERM (a checkpoint was written)

struct RunOptions {
    std::string outDir;  ///< output directory (required; the CLI resolves -o / output.dir)
    double until = -1;   ///< s, stop time; < 0 means the case's time.end
    int threads = 0;     ///< OpenMP threads; 0 keeps the OpenMP default
    bool quiet = false;  ///< console: warnings only, no progress
    /// Stop after the step at which the front (the first current_front probe) reaches
    /// diagnostics.front_reference_x, with the usual last outputs and checkpoint.
    bool stopAtFront = false;
    /// nigori run only: OUT may hold an earlier run, which is replaced; its files are kept in
    /// OUT/.replaced until the new run has written its first checkpoint (ReplacedRun).
    bool overwrite = false;
    /// B: refuse a case whose estimated memory exceeds it (`--max-memory`); 0: only the
    /// machine's memory and the process limits (CheckParticleBudget).
    double maxMemory = 0;
    /// Stop after this many steps (< 0: no limit), with the usual last outputs and checkpoint;
    /// for smoke tests (a resume does not keep it).
    std::int64_t maxSteps = -1;
};

/// Run a case to the end (or opt.until) and write into opt.outDir:
///   case.resolved.toml  every setting, defaults included (ResolvedToml)
///   lineage.toml        where the run came from (lineage.h; no parent for a fresh run)
///   run.log             the full log
///   diagnostics.csv     one row at t = 0, every output.diagnostics_every and at the end
///   fields/fields_<step>.h5 + fields/fields.xmf   snapshots at t = 0, every
///                       output.field_every and at the end (open fields.xmf in ParaView)
///   checkpoints/checkpoint_<step>.ckpt   the state after the step that reaches every
///                       output.checkpoint_every (and every output.checkpoint_wall_minutes
///                       of wall time), at the end, and on SIGINT/SIGTERM; only the newest
///                       output.checkpoint_keep are kept (0: all)
/// OUT must be new or empty, unless opt.overwrite: then the earlier run stays in OUT/.replaced
/// until this run has written its first checkpoint, and comes back if it ends before. Steps are
/// capped so that they land on the field and diagnostics times; this schedule is a function of the
/// simulated time and the settings alone, so a resumed run steps exactly as the uninterrupted one.
/// Returns the process exit code (ExitOk, ExitError, ExitStopped: non-finite values or a
/// too-small time step, a last field file is written but no checkpoint; ExitInterrupted:
/// SIGINT or SIGTERM, after writing fields and a checkpoint, with the resume command in the
/// message).
int RunCase(const Case& c, const RunOptions& opt);

/// `nigori resume OUT`: continues the run in outDir from the newest valid checkpoint in
/// OUT/checkpoints (a damaged one is reported by name and the one before it is used; damaged
/// files are then renamed to *.damaged), with the checkpoint's settings, to opt.until (or
/// time.end), exactly as if the run had not stopped. diagnostics.csv keeps its rows up to
/// the checkpoint's time and is appended to; field files after the checkpoint's step are
/// removed; run.log is appended to; lineage.toml gets a [[resume]] entry. opt.outDir is
/// ignored. Refused (ExitError, nothing changed): no valid checkpoint, or the checkpoint's
/// case is not OUT's (name or state-describing settings differ from OUT/case.resolved.toml).
int ResumeRun(const std::string& outDir, const RunOptions& opt);

/// `nigori branch CKPT -o OUT2 --set KEY=VALUE...`: a new run in opt.outDir that starts from
/// the checkpoint's state, with its settings changed by overrides (as --set). Settings that
/// describe the state (particles.*, domain.*, [[fluid]], [[wall]]) are refused, naming the
/// key. OUT2 must not exist or be empty. Its lineage.toml records the parent (checkpoint
/// path, state hash, file checksum, time, step, changed keys); so do its checkpoints.
/// Refused (ExitError, OUT2 not created): unreadable or damaged checkpoint, invalid or
/// state-describing overrides, OUT2 not empty, a checkpoint that does not fit its case.
int BranchRun(const std::string& checkpointPath, const std::vector<std::string>& overrides,
              const RunOptions& opt);

/// What an exception says, for a message: e.what(), but for std::bad_alloc (whose what() is
/// only "std::bad_alloc") what ran out and what to do.
std::string ErrorText(const std::exception& e);

/// A shell word for a path in a printed command ('quoted' if it needs it).
std::string ShellQuote(const std::string& s);

}  // namespace nigori

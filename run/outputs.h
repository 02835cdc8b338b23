#pragma once
/// The outputs of a run as objects, each with its clock and its resume rule: diagnostics.csv,
/// energy.csv, front.csv, the field files, deposit.csv, PNG frames and checkpoints. The driver
/// calls them in the order MakeRunOutputs registers them; a new output file is one class registered
/// there once.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "case/case.h"
#include "core/simulation.h"
#include "replay/checkpoint.h"
#include "run/run_directory.h"
#include "run/schedule.h"

namespace spdlog {
class logger;
}

namespace nigori {

enum class StartMode {
    Fresh,   ///< nigori run: from the case's initial state
    Resume,  ///< nigori resume: continues a run in its own directory
    Branch   ///< nigori branch, the shell's save: a new run directory from another state
};

/// What every output sees of the run it writes.
class RunContext {
  public:
    RunContext(Simulation& sim_, const Case& c_, spdlog::logger* log_ = nullptr)
        : sim(sim_), c(c_), log(log_), tol(c_) {}
    Simulation& sim;
    const Case& c;
    spdlog::logger* log;  ///< debug lines of what was written; may be null
    Tolerance tol;
    /// The diagnostics of the current state, measured once per step however many outputs
    /// ask (Simulation::Diagnose; time and step filled in).
    const Diagnostics& Diagnosed();

  private:
    std::int64_t diagnosedStep = -1;
    Diagnostics diagnosed;
};

/// One output of a run.
class Output {
  public:
    virtual ~Output() = default;
    /// The state at the start of a run that does not continue another (Fresh, Branch).
    virtual void Start(RunContext&) {}
    /// After every step (the output's own clock decides whether it writes).
    virtual void AfterStep(RunContext& run) = 0;
    /// The last state of a run that ends normally or by an interrupt: written unless it was
    /// written at this step already.
    virtual void Finish(RunContext&, bool /*interrupted*/) {}
    /// The run stopped on a failed step: an output that keeps the failed state for a
    /// post-mortem writes it (the fields); a checkpoint is never written of it.
    virtual void Failed(RunContext&) {}
    /// Where its files are, for the summary ("" for none).
    virtual std::string Summary() const { return ""; }
    /// s of wall time spent writing.
    double Seconds() const { return seconds; }

  protected:
    /// Times the scope into seconds.
    class Timed {
      public:
        explicit Timed(double& s_) : s(s_), t0(std::chrono::steady_clock::now()) {}
        ~Timed() {
            s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        }
        Timed(const Timed&) = delete;
        Timed& operator=(const Timed&) = delete;

      private:
        double& s;
        std::chrono::steady_clock::time_point t0;
    };
    double seconds = 0;
};

/// Checkpoints: after the step that reaches every output.checkpoint_every (and every
/// output.checkpoint_wall_minutes of wall time), at the end and on an interrupt; only the
/// newest output.checkpoint_keep are kept. A resumed run starts from its own newest one; a
/// branch's starting state is its parent's, so a branch writes its own even when it takes
/// no step.
class CheckpointOutput final : public Output {
  public:
    CheckpointOutput(const RunDirectory& dir, RunContext& run, StartMode mode,
                     std::optional<CheckpointParent> parent, std::string startedFrom);
    void AfterStep(RunContext& run) override;
    void Finish(RunContext& run, bool interrupted) override;
    std::string Summary() const override;
    /// The newest checkpoint of the run ("" before any) and its time (s).
    const std::string& Newest() const { return newest; }
    double NewestTime() const { return newestTime; }
    int Written() const { return written; }
    /// Called once, after the first checkpoint this run writes (ReplacedRun::Discard).
    void OnFirstWritten(std::function<void()> f) { onFirst = std::move(f); }

  private:
    void Write(RunContext& run, const char* why);
    RunDirectory dir;
    std::optional<CheckpointParent> parent;
    std::string caseText;
    OutputClock clock;
    const char* pending = nullptr;  ///< a checkpoint due, waiting for a restart point
    double wallSeconds;
    std::chrono::steady_clock::time_point lastWall;
    std::int64_t lastStep;
    std::string newest;
    double newestTime;
    int written = 0;
    std::function<void()> onFirst;
};

/// The outputs of a run directory, in the order they are called.
struct RunOutputs {
    std::vector<std::unique_ptr<Output>> all;
    CheckpointOutput* checkpoints = nullptr;  ///< also in all
    double Seconds() const;
};

/// The registry: every output file of a run directory for this run. parent is stored in the
/// checkpoints; startedFrom is the checkpoint a resumed run or a branch starts from.
RunOutputs MakeRunOutputs(const RunDirectory& dir, RunContext& run, StartMode mode,
                          std::optional<CheckpointParent> parent, std::string startedFrom);

/// The rows the shell keeps in memory at the diagnostics times, and what `save` writes of
/// them: each row with the front-passage time it had then, so front.csv reads as a run's.
struct RecordedRow {
    Diagnostics d;
    Real frontPassTime = -1;  ///< s, SimulationCounters::frontPassTime at the row
    EnergyReport energy;      ///< the energy.csv row (Simulation::Energy)
};

/// diagnostics.csv rows kept in memory (the shell's branches).
class RowRecorder final : public Output {
  public:
    RowRecorder(std::vector<RecordedRow>& rows_, const Case& c, double t)
        : rows(rows_), tol(c), clock(c.output.diagnosticsEvery, t, tol) {}
    void AfterStep(RunContext& run) override;
    /// Appends the row of the current state.
    static void Record(RunContext& run, std::vector<RecordedRow>& rows);

  private:
    std::vector<RecordedRow>& rows;
    Tolerance tol;
    OutputClock clock;
};

/// Writes a whole run directory of the current state, as a run that ended now would leave
/// it (the shell's save): case.resolved.toml, lineage.toml with parent, diagnostics.csv,
/// energy.csv and front.csv of rows, one field file, deposit.csv, a checkpoint and run.log of
/// logLines. Throws std::runtime_error on an I/O error.
struct SavedRun {
    std::string checkpoint;   ///< its path
    std::size_t rows = 0;     ///< diagnostics rows written
    std::size_t leftOut = 0;  ///< earlier rows left out: their probe columns differ
};
SavedRun WriteRunDirectory(const RunDirectory& dir, RunContext& run,
                           const std::vector<RecordedRow>& rows,
                           const std::optional<CheckpointParent>& parent,
                           const std::string& logText);

}  // namespace nigori

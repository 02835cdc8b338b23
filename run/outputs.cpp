#include "run/outputs.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>

#include "case/case_loader.h"
#include "io/deposit_writer.h"
#include "io/diagnostics_writer.h"
#include "io/energy_writer.h"
#include "io/field_writer.h"
#include "io/frame_writer.h"
#include "io/front_writer.h"
#include "io/lineage.h"

namespace nigori {

namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// An output written at t = 0 (Start), after the steps that reach every `every` seconds, and
/// at the end unless the last step was written (Finish). A resumed run continues after its
/// start step, which the run it continues wrote.
class PeriodicOutput : public Output {
  public:
    PeriodicOutput(RunContext& run, double every, StartMode mode)
        : clock(every, run.sim.Time(), run.tol),
          lastStep(mode == StartMode::Resume ? run.sim.StepCount() : -1) {}
    void Start(RunContext& run) override { Written(run); }
    void AfterStep(RunContext& run) override {
        if (clock.Tick(run.sim.Time())) Written(run);
    }
    void Finish(RunContext& run, bool) override {
        if (lastStep != run.sim.StepCount()) Written(run);
    }

  protected:
    /// Writes the current state.
    virtual void Write(RunContext& run) = 0;
    /// Resume: whether the run it continues wrote this output of the start state. A kill
    /// between the final checkpoint and the final outputs leaves it unwritten (issue 15 item
    /// 3); Finish then writes it, even when the resumed run takes no step.
    void StartStateWritten(bool written) {
        if (!written) lastStep = -1;
    }
    /// Whether the CSV file at path ends with a row of the current time.
    static bool EndsAtNow(const std::filesystem::path& path, RunContext& run) {
        const double last = DiagnosticsWriter::LastRowTime(path.string());
        const double t = run.sim.Time();
        return std::abs(last - t) <= run.tol(t);
    }

  private:
    void Written(RunContext& run) {
        const Timed timed(seconds);
        Write(run);
        lastStep = run.sim.StepCount();
    }
    OutputClock clock;
    std::int64_t lastStep;
};

/// diagnostics.csv at t = 0, every output.diagnostics_every and at the end. Resume: keeps the
/// rows up to the start time and appends.
class DiagnosticsOutput final : public PeriodicOutput {
  public:
    DiagnosticsOutput(const RunDirectory& dir, RunContext& run, StartMode mode)
        : PeriodicOutput(run, run.c.output.diagnosticsEvery, mode) {
        const bool resume = mode == StartMode::Resume;
        if (resume) {
            const bool existed = std::filesystem::exists(dir.Diagnostics());
            const std::size_t kept =
                DiagnosticsWriter::KeepRowsUpTo(dir.Diagnostics().string(), run.sim.Time());
            if (run.log && (existed || run.sim.Time() <= 0)) {
                run.log->info("diagnostics.csv: kept {} row(s) up to t = {} s, appending", kept,
                              run.sim.Time());
            } else if (run.log) {
                run.log->warn(
                    "diagnostics.csv was missing: it starts anew at t = {} s (the rows before "
                    "are lost)",
                    run.sim.Time());
            }
        }
        writer = std::make_unique<DiagnosticsWriter>(
            dir.Diagnostics().string(),
            resume ? DiagnosticsWriter::Mode::Append : DiagnosticsWriter::Mode::Create);
        if (resume) StartStateWritten(EndsAtNow(dir.Diagnostics(), run));
    }
    std::string Summary() const override { return "diagnostics.csv"; }

  private:
    void Write(RunContext& run) override { writer->Write(run.Diagnosed()); }
    std::unique_ptr<DiagnosticsWriter> writer;
};

/// energy.csv at the diagnostics times (the lineage's energy budget, core/energy_budget.h).
/// Resume: as diagnostics.
class EnergyOutput final : public PeriodicOutput {
  public:
    EnergyOutput(const RunDirectory& dir, RunContext& run, StartMode mode)
        : PeriodicOutput(run, run.c.output.diagnosticsEvery, mode),
          writer(dir.Energy().string(), mode == StartMode::Resume, run.sim.Time()) {
        if (mode == StartMode::Resume) StartStateWritten(EndsAtNow(dir.Energy(), run));
        const EnergyCounters& e = run.sim.Counters().energy;
        if (e.since > 0 && run.log)
            run.log->info(
                "energy.csv: the energy budget of this lineage starts at t = {} s "
                "(column budget_start: a checkpoint older than the energy counters, "
                "format version < 4, was continued)",
                e.since);
    }
    std::string Summary() const override { return "energy.csv"; }

  private:
    void Write(RunContext& run) override { writer.Write(run.sim.Energy()); }
    EnergyWriter writer;
};

/// front.csv, with a current_front probe, at the diagnostics times. Resume: as diagnostics.
class FrontOutput final : public PeriodicOutput {
  public:
    FrontOutput(const RunDirectory& dir, RunContext& run, StartMode mode)
        : PeriodicOutput(run, run.c.output.diagnosticsEvery, mode),
          writer(dir.Front().string(), mode == StartMode::Resume, run.sim.Time()) {
        if (mode == StartMode::Resume) StartStateWritten(EndsAtNow(dir.Front(), run));
    }
    static bool Wanted(const Simulation& sim) {
        return FrontWriter::ProbeIndex(sim.Settings()) >= 0;
    }
    std::string Summary() const override { return "front.csv"; }

  private:
    void Write(RunContext& run) override { writer.Write(run.sim, run.Diagnosed()); }
    FrontWriter writer;
};

/// fields/fields_<step>.h5 and fields.xmf at t = 0, every output.field_every, at the end and
/// of a failed state. Resume: the field files after the start step are removed (they are
/// written again).
class FieldsOutput final : public PeriodicOutput {
  public:
    FieldsOutput(const RunDirectory& dir, RunContext& run, StartMode mode)
        : PeriodicOutput(run, run.c.output.fieldEvery, mode), writer(dir.Fields().string()) {
        if (mode != StartMode::Resume) return;
        const std::int64_t step = run.sim.StepCount();
        if (const int dropped = writer.DropAfter(step); dropped > 0 && run.log)
            run.log->info("removed {} field file(s) after step {} (they are written again)",
                          dropped, step);
        std::error_code ec;
        StartStateWritten(std::filesystem::exists(dir.Fields() / FieldWriter::FileName(step), ec));
    }
    void Failed(RunContext& run) override { Finish(run, false); }
    std::string Summary() const override {
        return fmt::format("fields/fields.xmf ({} snapshots written; open it in ParaView)", files);
    }

  private:
    void Write(RunContext& run) override {
        Simulation& sim = run.sim;
        writer.Write(sim.Particles(), sim.Time(), sim.StepCount());
        ++files;
        if (run.log)
            run.log->debug("fields: step {}, t = {} s -> {}", sim.StepCount(), sim.Time(),
                           FieldWriter::FileName(sim.StepCount()));
    }
    FieldWriter writer;
    int files = 0;
};

/// deposit.csv, with sediment, at the field times (and of a failed state, as the fields).
/// Resume: keeps the rows up to the start time and appends.
class DepositOutput final : public PeriodicOutput {
  public:
    DepositOutput(const RunDirectory& dir, RunContext& run, StartMode mode)
        : PeriodicOutput(run, run.c.output.fieldEvery, mode),
          writer(dir.Deposit().string(), mode == StartMode::Resume, run.sim.Time(),
                 run.c.output.depositBinWidth, run.sim.Particles().classNames) {
        if (mode == StartMode::Resume) StartStateWritten(EndsAtNow(dir.Deposit(), run));
    }
    void Failed(RunContext& run) override { Finish(run, false); }
    std::string Summary() const override { return "deposit.csv"; }

  private:
    void Write(RunContext& run) override { writer.Write(run.sim); }
    DepositWriter writer;
};

/// frames/frame_NNNNN.png every output.frame_every (and at the start if it is a frame time).
/// Resume and branch: the frames of an earlier run from the start time on are removed.
class FramesOutput final : public Output {
  public:
    FramesOutput(const RunDirectory& dir, RunContext& run)
        : writer(run.c, dir.Frames().string(), run.sim.Time()),
          clock(run.c.output.frameEvery, run.sim.Time(), run.tol) {}
    void Start(RunContext& run) override {
        const double t = run.sim.Time();
        const double every = run.c.output.frameEvery;
        if (std::abs(t - std::round(t / every) * every) <= run.tol(t)) Write(run);
    }
    void AfterStep(RunContext& run) override {
        if (clock.Tick(run.sim.Time())) Write(run);
    }
    std::string Summary() const override {
        return fmt::format("frames/ ({} written, {:.2f} s)", writer.Written(), writer.Seconds());
    }

  private:
    void Write(RunContext& run) {
        const Timed timed(seconds);
        writer.Write(run.sim.Particles(), run.sim.Time());
    }
    FrameWriter writer;
    OutputClock clock;
};

}  // namespace

const Diagnostics& RunContext::Diagnosed() {
    if (diagnosedStep != sim.StepCount()) {
        diagnosed = sim.Diagnose();
        diagnosed.time = sim.Time();
        diagnosed.step = sim.StepCount();
        diagnosedStep = sim.StepCount();
    }
    return diagnosed;
}

CheckpointOutput::CheckpointOutput(const RunDirectory& dir_, RunContext& run, StartMode mode,
                                   std::optional<CheckpointParent> parent_, std::string startedFrom)
    : dir(dir_),
      parent(std::move(parent_)),
      caseText(ResolvedToml(run.c)),
      clock(run.c.output.checkpointEvery, run.sim.Time(), run.tol),
      wallSeconds(60 * static_cast<double>(run.c.output.checkpointWallMinutes)),
      lastWall(Clock::now()),
      lastStep(mode == StartMode::Resume ? run.sim.StepCount() : -1),
      newest(std::move(startedFrom)),
      newestTime(run.sim.Time()) {}

void CheckpointOutput::AfterStep(RunContext& run) {
    // Checkpoints never shorten a step: they are taken after the first step that reaches
    // their time and leaves a restart point (Simulation::AtRestartPoint: at most
    // pressure.amg_reuse - 1 steps later), so their settings do not change the trajectory.
    if (clock.Tick(run.sim.Time())) {
        pending = "output.checkpoint_every";
    } else if (!pending && wallSeconds > 0 && Since(lastWall) >= wallSeconds) {
        pending = "output.checkpoint_wall_minutes";
    }
    if (pending && run.sim.AtRestartPoint()) {
        Write(run, pending);
        pending = nullptr;
    }
}

void CheckpointOutput::Finish(RunContext& run, bool interrupted) {
    if (lastStep != run.sim.StepCount()) Write(run, interrupted ? "interrupt" : "end");
}

std::string CheckpointOutput::Summary() const {
    return fmt::format("checkpoints/ ({} written)", written);
}

void CheckpointOutput::Write(RunContext& run, const char* why) {
    const Timed timed(seconds);
    const Simulation& sim = run.sim;
    const Checkpoint ck = CaptureCheckpoint(sim, caseText, parent);
    const std::filesystem::path path = dir.CheckpointPath(sim.StepCount());
    WriteCheckpointFile(ck, path.string());
    const int pruned = PruneCheckpoints(dir.Checkpoints().string(), run.c.output.checkpointKeep);
    lastStep = sim.StepCount();
    lastWall = Clock::now();
    newest = path.string();
    newestTime = sim.Time();
    ++written;
    if (written == 1 && onFirst) onFirst();
    if (run.log)
        run.log->debug("checkpoint ({}): step {}, t = {} s, state {} -> {}{}", why, sim.StepCount(),
                       sim.Time(), HashText(ck.stateHash), path.filename().string(),
                       pruned > 0 ? fmt::format(" ({} old one(s) removed)", pruned) : "");
}

double RunOutputs::Seconds() const {
    double s = 0;
    for (const auto& o : all) s += o->Seconds();
    return s;
}

RunOutputs MakeRunOutputs(const RunDirectory& dir, RunContext& run, StartMode mode,
                          std::optional<CheckpointParent> parent, std::string startedFrom) {
    RunOutputs out;
    out.all.push_back(std::make_unique<DiagnosticsOutput>(dir, run, mode));
    out.all.push_back(std::make_unique<EnergyOutput>(dir, run, mode));
    if (FrontOutput::Wanted(run.sim))
        out.all.push_back(std::make_unique<FrontOutput>(dir, run, mode));
    out.all.push_back(std::make_unique<FieldsOutput>(dir, run, mode));
    if (run.sim.HasSediment()) out.all.push_back(std::make_unique<DepositOutput>(dir, run, mode));
    if (run.c.output.frameEvery > 0) out.all.push_back(std::make_unique<FramesOutput>(dir, run));
    auto checkpoints = std::make_unique<CheckpointOutput>(dir, run, mode, std::move(parent),
                                                          std::move(startedFrom));
    out.checkpoints = checkpoints.get();
    out.all.push_back(std::move(checkpoints));
    return out;
}

void RowRecorder::Record(RunContext& run, std::vector<RecordedRow>& rows) {
    rows.push_back({run.Diagnosed(), run.sim.Counters().frontPassTime, run.sim.Energy()});
}

void RowRecorder::AfterStep(RunContext& run) {
    if (clock.Tick(run.sim.Time())) Record(run, rows);
}

SavedRun WriteRunDirectory(const RunDirectory& dir, RunContext& run,
                           const std::vector<RecordedRow>& given,
                           const std::optional<CheckpointParent>& parent,
                           const std::string& logText) {
    Simulation& sim = run.sim;
    const RunDirectoryLock lock(dir);
    dir.Create();
    const std::string caseText = ResolvedToml(run.c);
    WriteTextFile(dir.Resolved(), caseText);
    Lineage lineage;
    lineage.run = dir.Root().string();
    lineage.caseName = run.c.name;
    lineage.created = UtcNow();
    lineage.parent = parent;
    if (parent) lineage.parentRun = RunDirectoryOf(parent->checkpoint);
    WriteLineage(dir.Root().string(), lineage);

    // Rows with the probe columns of the newest (a set may have changed them).
    std::vector<RecordedRow> rows = given;
    if (rows.empty() || rows.back().d.step != sim.StepCount()) RowRecorder::Record(run, rows);
    const auto sameProbes = [&](const Diagnostics& d) {
        const auto& last = rows.back().d.probes;
        if (d.probes.size() != last.size()) return false;
        for (std::size_t k = 0; k < d.probes.size(); ++k)
            if (d.probes[k].first != last[k].first) return false;
        return true;
    };
    std::size_t first = rows.size() - 1;
    while (first > 0 && sameProbes(rows[first - 1].d)) --first;
    {
        DiagnosticsWriter writer(dir.Diagnostics().string());
        for (std::size_t k = first; k < rows.size(); ++k) writer.Write(rows[k].d);
    }
    {
        EnergyWriter writer(dir.Energy().string(), false, 0);
        for (std::size_t k = first; k < rows.size(); ++k) writer.Write(rows[k].energy);
    }
    if (const int probe = FrontWriter::ProbeIndex(sim.Settings()); probe >= 0) {
        FrontWriter writer(dir.Front().string(), false, 0);
        for (std::size_t k = first; k < rows.size(); ++k)
            writer.Write(rows[k].d, probe, rows[k].frontPassTime);
    }
    FieldWriter(dir.Fields().string()).Write(sim.Particles(), sim.Time(), sim.StepCount());
    if (sim.HasSediment())
        DepositWriter(dir.Deposit().string(), false, 0, run.c.output.depositBinWidth,
                      sim.Particles().classNames)
            .Write(sim);
    const std::filesystem::path ckPath = dir.CheckpointPath(sim.StepCount());
    const Checkpoint ck = CaptureCheckpoint(sim, caseText, parent);
    WriteCheckpointFile(ck, ckPath.string());
    WriteTextFile(dir.Log(), logText + fmt::format("{} save {} (t = {} s, step {}, state {})\n",
                                                   UtcNow(), dir.Root().string(), sim.Time(),
                                                   sim.StepCount(), HashText(ck.stateHash)));
    return {ckPath.string(), rows.size() - first, first};
}

}  // namespace nigori

#include "run/run.h"

#include <fmt/format.h>
#include <omp.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <new>
#include <optional>
#include <string_view>

#include "case/case_loader.h"
#include "core/probes.h"
#include "io/lineage.h"
#include "replay/checkpoint.h"
#include "run/driver.h"
#include "run/interrupt.h"
#include "run/progress.h"
#include "run/run_directory.h"
#include "run/run_log.h"
#include "run/schedule.h"
#include "run/start.h"

#ifndef NIGORI_VERSION
#define NIGORI_VERSION "unknown"
#endif

namespace nigori {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double Seconds(Clock::time_point since) {
    return std::chrono::duration<double>(Clock::now() - since).count();
}

/// Everything a run command starts from.
struct Launch {
    StartMode mode = StartMode::Fresh;
    RunStart start;                          ///< settings and simulation
    std::string from;                        ///< the checkpoint it starts from (Resume, Branch)
    std::optional<CheckpointParent> parent;  ///< the run's parent, stored in its checkpoints
    std::string parentRun;                   ///< the parent's run directory ("" if unknown)
    std::vector<std::string> damaged;        ///< Resume: damaged newer checkpoints, set aside
    double setupSeconds = 0;                 ///< s spent before the run (building, restoring)
};

/// What Execute did to the directory before the log existed.
struct Prepared {
    int temporaries = 0;  ///< Resume: *.tmp files a killed run left, removed
    std::vector<std::string> movedAside;
    std::string lineageWarning;
    std::string lockNote;      ///< a stale lock taken over
    std::string replacedNote;  ///< --overwrite: where the earlier run is kept (ReplacedRun)
    ReplacedRun* replaced = nullptr;
    /// s, the stop time: --until, else (resume) the --until the run was started with, else
    /// time.end (< 0).
    double until = -1;
    std::string untilNote;  ///< how a resume's stop time was chosen, for the log
};

void LogStart(spdlog::logger& log, const Launch& l, const RunDirectory& dir, const Prepared& prep) {
    const Case& c = l.start.c;
    log.info("nigori {}: case '{}' from {}", NIGORI_VERSION, c.name, c.sourcePath);
    log.info("output directory {}", dir.Root().string());
    if (!prep.replacedNote.empty()) log.info("{}", prep.replacedNote);
    if (prep.temporaries > 0)
        log.info("removed {} temporary file(s) (*.tmp) left by the run that stopped",
                 prep.temporaries);
    for (const std::string& moved : prep.movedAside)
        log.warn("damaged checkpoint set aside as {}", moved);
    if (!prep.lineageWarning.empty()) log.warn("{}", prep.lineageWarning);
    if (!prep.lockNote.empty()) log.warn("{}", prep.lockNote);
    log.info("OpenMP threads: {}", omp_get_max_threads());
    const Simulation& sim = *l.start.sim;
    if (l.mode == StartMode::Fresh) return;
    log.info("{} from {} (t = {} s, step {}, state {})",
             l.mode == StartMode::Resume ? "resuming" : "branching", l.from, sim.Time(),
             sim.StepCount(), HashText(sim.StateHash()));
    if (l.mode == StartMode::Branch && l.parent) {
        for (const KeyChangeRecord& k : l.parent->changes)
            log.info("  changed {}: {} -> {}", k.key, k.from.empty() ? "(unset)" : k.from,
                     k.to.empty() ? "(unset)" : k.to);
        if (l.parent->changes.empty()) log.info("  settings unchanged");
    }
}

/// Progress on the console (a bar on a terminal, a line per tenth otherwise) and the
/// pressure-convergence warnings, summarised.
class RunObserver {
  public:
    RunObserver(spdlog::logger& log_, const RunOptions& opt, std::shared_ptr<ConsoleLine> line_,
                double tStart_, double tEnd_)
        : log(log_),
          line(std::move(line_)),
          plain(!opt.quiet && isatty(STDOUT_FILENO) != 1),
          tStart(tStart_),
          tEnd(tEnd_),
          started(Clock::now()) {
        if (!opt.quiet && !plain) bar = std::make_unique<ProgressBar>(line, tStart, tEnd);
    }
    void operator()(const Simulation& sim, StepStatus status) {
        if ((status & FatalStepStatus) != 0) {
            if (bar) bar->Finish(sim);
            bar.reset();
            const Stage stage = sim.NonFiniteStage();
            log.error("stopped at step {}, t = {} s: {}{}{}", sim.StepCount(), sim.Time(),
                      DescribeStepStatus(status),
                      (status & NonFinite) != 0 && stage != Stage::Count
                          ? fmt::format(" (first after stage {})", StageName(stage))
                          : std::string(),
                      Culprit(sim, status));
            return;
        }
        if ((status & PressureNotConverged) != 0) WarnNotConverged(sim, status);
        if (bar) bar->Update(sim);
        ReportProgress(sim);
    }
    void Finish(const Simulation& sim) {
        if (bar) bar->Finish(sim);
    }

  private:
    /// "; particle ..." naming the particle that stopped the run (issue 15 item 13): the first
    /// non-finite one, or for a collapsed time step the fastest one.
    static std::string Culprit(const Simulation& sim, StepStatus status) {
        const ParticleArrays& p = sim.Particles();
        const bool nonFinite = (status & NonFinite) != 0;
        const std::size_t i = nonFinite ? FirstNonFiniteFluid(p) : FastestFluid(p);
        if (i >= p.Size()) return "";
        const auto& blocks = sim.Settings().fluidBlocks;
        const auto& inlets = sim.Settings().inlets;
        const std::size_t b = static_cast<std::size_t>(p.group[i]);
        const std::string from =
            b < blocks.size() ? fmt::format("fluid block '{}'", blocks[b].name)
            : b - blocks.size() < inlets.size()
                ? fmt::format("from inlet '{}'", inlets[b - blocks.size()].name)
                : std::string("fluid block '?'");
        return fmt::format(
            "; {} particle: id {} ({}) at ({:g}, {:g}) m, u = ({:g}, "
            "{:g}) m/s, p = {:g} Pa",
            nonFinite ? "the first non-finite" : "the fastest", p.id[i], from,
            static_cast<double>(p.x[i].x()), static_cast<double>(p.x[i].y()),
            static_cast<double>(p.u[i].x()), static_cast<double>(p.u[i].y()),
            static_cast<double>(p.p[i]));
    }

    void WarnNotConverged(const Simulation& sim, StepStatus status) {
        ++notConverged;
        ++pending;
        if (Clock::now() - lastWarning <= std::chrono::seconds(10)) return;
        if (notConverged == 1) {
            log.warn("step {}, t = {} s: {} (residual {:.3e}); repeats are summarised",
                     sim.StepCount(), sim.Time(), DescribeStepStatus(status),
                     static_cast<double>(sim.LastPpeResidual()));
        } else {
            log.warn(
                "pressure not converged in {} more step(s), last at step {}, t = {} s "
                "(residual {:.3e})",
                pending, sim.StepCount(), sim.Time(), static_cast<double>(sim.LastPpeResidual()));
        }
        pending = 0;
        lastWarning = Clock::now();
    }
    /// A line at every tenth of the run: run.log always, stdout when it is not a terminal.
    void ReportProgress(const Simulation& sim) {
        const double span = tEnd - tStart;
        const int now =
            span > 0 ? static_cast<int>(std::floor(10 * (sim.Time() - tStart) / span + 1e-9)) : 10;
        if (now <= decile) return;
        decile = std::min(now, 10);
        const double wall = Seconds(started);
        const double done = sim.Time() - tStart;
        const double eta = done > 0 ? (tEnd - sim.Time()) * wall / done : 0.0;
        const std::string msg = fmt::format(
            "{:3d}%  t {:.6g}/{:.6g} s  step {}  dt {:.3e} s  ppe {}  wall {}  ETA {}", 10 * decile,
            sim.Time(), tEnd, sim.StepCount(), static_cast<double>(sim.LastDt()),
            sim.LastPpeIterations(), FormatDuration(wall), FormatDuration(eta));
        log.debug("progress {}", msg);
        if (plain) {
            std::lock_guard lock(line->mutex);
            fmt::print(stdout, "{}\n", msg);
            std::fflush(stdout);
        }
    }

    spdlog::logger& log;
    std::shared_ptr<ConsoleLine> line;
    std::unique_ptr<ProgressBar> bar;
    bool plain;
    double tStart, tEnd;
    Clock::time_point started;
    int decile = 0;
    std::int64_t notConverged = 0, pending = 0;
    Clock::time_point lastWarning{};
};

void LogSummary(spdlog::logger& log, const Simulation& sim, const DriveResult& r,
                const RunOutputs& outputs, const RunDirectory& dir, double totalSeconds,
                double setupSeconds) {
    log.info(
        "{} steps, t = {} .. {} s, wall {:.2f} s (setup {:.2f} s, stepping {:.2f} s, "
        "output {:.2f} s)",
        r.steps, r.t0, r.t1, totalSeconds, setupSeconds, r.stepSeconds, outputs.Seconds());
    if (r.stepSeconds > 0 && r.steps > 0)
        log.info("{:.4g} fluid-particle-steps per second, {:.3g} ms per step",
                 r.fluidParticleSteps / r.stepSeconds,
                 1e3 * r.stepSeconds / static_cast<double>(r.steps));
    const StageTimers& timers = sim.Timers();
    double stageTotal = 0;
    for (const double s : timers.seconds) stageTotal += s;
    std::string stages;
    for (int s = 0; s < static_cast<int>(Stage::Count); ++s) {
        const double sec = timers.seconds[static_cast<std::size_t>(s)];
        stages += fmt::format("{}{} {:.3f} s ({:.1f}%)", s == 0 ? "" : ", ",
                              StageName(static_cast<Stage>(s)), sec,
                              stageTotal > 0 ? 100 * sec / stageTotal : 0.0);
    }
    log.info("stages: {}", stages);
    const StepLimitCounts& limits = sim.StepLimits();
    std::int64_t limitSteps = 0;
    for (const std::int64_t n : limits.steps) limitSteps += n;
    std::string setBy;
    for (int l = 0; l < static_cast<int>(StepLimit::Count); ++l) {
        const auto k = static_cast<std::size_t>(l);
        if (limits.steps[k] == 0) continue;
        setBy += fmt::format(
            "{}{} {:.1f}% (mean {:.3g} ms)", setBy.empty() ? "" : ", ",
            StepLimitName(static_cast<StepLimit>(l)),
            100.0 * static_cast<double>(limits.steps[k]) / static_cast<double>(limitSteps),
            1e3 * limits.seconds[k] / static_cast<double>(limits.steps[k]));
    }
    if (!setBy.empty()) log.info("time step set by (share of the steps): {}", setBy);
    if (r.notConverged > 0)
        log.warn("pressure did not converge in {} of {} steps", r.notConverged, r.steps);
    std::string files;
    for (const auto& o : outputs.all) {
        const std::string s = o->Summary();
        if (!s.empty()) files += s + ", ";
    }
    log.info("results in {}: {}run.log, case.resolved.toml, lineage.toml", dir.Root().string(),
             files);
}

/// The run: outputs, the driver loop, the last messages. Returns the exit code.
int DriveAndReport(Launch& l, const RunOptions& opt, const RunDirectory& dir, spdlog::logger& log,
                   const std::shared_ptr<ConsoleLine>& line, const Prepared& prepared) {
    const auto started = Clock::now();
    const Case& c = l.start.c;
    Simulation& sim = *l.start.sim;
    LogStart(log, l, dir, prepared);
    const double setupSeconds = l.setupSeconds + Seconds(started);
    const double tStart = sim.Time();
    const double tEnd = prepared.until >= 0 ? prepared.until : static_cast<double>(c.sim.time.end);
    if (!prepared.untilNote.empty()) log.info("{}", prepared.untilNote);
    log.info("{} particles ({} fluid), spacing {} m; simulating t = {} .. {} s (setup {:.2f} s)",
             sim.Particles().Size(), sim.NumFluid(), static_cast<double>(c.sim.particles.spacing),
             tStart, tEnd, setupSeconds);
    RunContext run(sim, c, &log);
    if (run.tol.Reached(tStart, tEnd) && l.mode != StartMode::Fresh) {
        if (opt.until >= 0)
            log.warn("the run is already at t = {} s, not before --until {} s: nothing to run",
                     tStart, tEnd);
        else
            log.warn(
                "the run is already at t = {} s, not before the end time {} s; pass --until T "
                "to go on",
                tStart, tEnd);
    } else if (tEnd < tStart) {
        log.warn("end time {} s is before the start time {} s", tEnd, tStart);
    }

    RunOutputs outputs = MakeRunOutputs(dir, run, l.mode, l.parent, l.from);
    if (prepared.replaced != nullptr)
        outputs.checkpoints->OnFirstWritten([&] {
            prepared.replaced->Discard();
            log.info(
                "the first checkpoint is written, so the earlier run's files are removed "
                "({})",
                dir.Replaced().string());
            if (!prepared.replaced->Note().empty()) log.warn("{}", prepared.replaced->Note());
        });
    if (l.mode != StartMode::Resume)
        for (auto& o : outputs.all) o->Start(run);
    StepSchedule schedule(c, tStart);
    RunObserver observer(log, opt, line, tStart, tEnd);
    InterruptGuard interrupt;
    DriveLimits limits;
    limits.tEnd = tEnd;
    limits.maxSteps = opt.maxSteps;
    limits.interrupted = [] { return InterruptGuard::Requested(); };
    if (opt.stopAtFront) {
        limits.stopHere = [&] {
            if (sim.Counters().frontPassTime < 0) return false;
            log.info(
                "the front reached diagnostics.front_reference_x = {} m at t = {} s; stopping "
                "there (--stop-at-front)",
                c.sim.diagnostics.frontReferenceX, sim.Counters().frontPassTime);
            return true;
        };
    }
    const DriveResult r =
        Drive(run, schedule, outputs.all, limits,
              [&](const Simulation& s, StepStatus status) { observer(s, status); });
    if (!r.failed || !r.error.empty()) observer.Finish(sim);
    const CheckpointOutput& ck = *outputs.checkpoints;
    if (!r.error.empty()) {
        log.error("{}: the run cannot go on, and no output is written of the unfinished step",
                  r.error);
        if (!ck.Newest().empty())
            log.warn(
                "the newest checkpoint is {} (t = {} s); continue from it where more memory "
                "is free with: nigori resume {}",
                ck.Newest(), ck.NewestTime(), ShellQuote(dir.Root().string()));
        else
            log.warn(
                "no checkpoint was written before; run the case again where more memory "
                "is free, or raise particles.spacing");
    } else if (r.interrupted) {
        log.warn(
            "interrupted by {} at step {}, t = {} s; the current state was written to {}. "
            "Continue with: nigori resume {}",
            InterruptGuard::SignalName(), sim.StepCount(), sim.Time(), ck.Newest(),
            ShellQuote(dir.Root().string()));
    } else if (r.failed && !ck.Newest().empty()) {
        log.warn(
            "no checkpoint is written of a failed state; the newest is {} (t = {} s). To try "
            "again from there with a smaller time step: nigori branch {} -o OUT2 --set "
            "time.cfl={:g}",
            ck.Newest(), ck.NewestTime(), ShellQuote(ck.Newest()),
            static_cast<double>(c.sim.time.cfl) / 2);
    }
    LogSummary(log, sim, r, outputs, dir, Seconds(started), setupSeconds);
    if (!r.error.empty()) return ExitError;
    if (r.failed) return ExitStopped;
    return r.interrupted ? ExitInterrupted : ExitOk;
}

/// Why a fresh run does not write into dir, which holds an earlier run (issue 15 item 1).
std::string HoldsRunMessage(const RunDirectory& dir) {
    std::error_code ec;
    const std::string out = ShellQuote(dir.Root().string());
    if (!fs::is_directory(dir.Root(), ec))
        return fmt::format("{}: exists and is not a directory; choose another -o", out);
    const bool resumable = !dir.ListCheckpoints().empty();
    return fmt::format(
        "{} holds an earlier run; pass --overwrite to replace it (its files are kept until the "
        "new run has written its first checkpoint){}, or choose another -o (nothing was "
        "changed)",
        out, resumable ? fmt::format(", continue it with: nigori resume {}", out) : "");
}

/// Prepares the directory (stale files, damaged checkpoints, lineage, resolved case).
Prepared Prepare(const Launch& l, const RunOptions& opt, const RunDirectory& dir,
                 Prepared prepared) {
    dir.Create();
    if (l.mode == StartMode::Resume) prepared.temporaries = dir.RemoveTemporaries();
    for (const std::string& damaged : l.damaged) {
        const std::string aside = damaged + ".damaged";
        fs::rename(damaged, aside);
        prepared.movedAside.push_back(aside);
    }
    Lineage lineage;
    lineage.run = opt.outDir;
    lineage.caseName = l.start.c.name;
    lineage.created = UtcNow();
    lineage.parent = l.parent;
    lineage.parentRun = l.parentRun;
    prepared.until = opt.until;
    if (opt.until >= 0) lineage.until = opt.until;
    if (l.mode == StartMode::Resume) {
        try {
            if (auto earlier = ReadLineage(dir.Root().string())) lineage = std::move(*earlier);
        } catch (const std::exception& e) {
            prepared.lineageWarning = fmt::format("{}; writing it anew", ErrorText(e));
        }
        // Without --until a resume continues the run it was: to its own --until (issue 15
        // item 12); with one, that is the run's stop time from now on, unless the run is
        // already there (a resume that runs nothing changes nothing in the lineage).
        const double now = static_cast<double>(l.start.sim->Time());
        const Tolerance tol(l.start.c);
        if (opt.until >= 0) {
            if (!tol.Reached(now, opt.until)) lineage.until = opt.until;
        } else if (lineage.until) {
            prepared.until = *lineage.until;
            prepared.untilNote = fmt::format(
                "continuing to t = {} s, the --until the run was started with (pass --until T "
                "to go elsewhere)",
                *lineage.until);
        }
        const double stop =
            prepared.until >= 0 ? prepared.until : static_cast<double>(l.start.c.sim.time.end);
        if (!tol.Reached(now, stop))
            lineage.resumes.push_back(
                {fs::path(l.from).filename().string(), now, l.start.sim->StepCount(), UtcNow()});
    }
    // A resume writes the resolved case only where it is missing (the run's own is kept).
    if (l.mode != StartMode::Resume || !fs::exists(dir.Resolved()))
        WriteTextFile(dir.Resolved(), ResolvedToml(l.start.c));
    WriteLineage(dir.Root().string(), lineage);
    return prepared;
}

/// Prepares the directory, opens the log and drives the run.
int Execute(Launch& l, const RunOptions& opt) {
    if (opt.outDir.empty()) {
        fmt::print(stderr, "error: no output directory given\n");
        return ExitError;
    }
    const RunDirectory dir(opt.outDir);
    std::optional<RunDirectoryLock> lock;  // one writer at a time, until the run ends
    try {
        lock.emplace(dir);
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}\n", ErrorText(e));
        return ExitError;
    }
    if (l.mode == StartMode::Fresh && !opt.overwrite && RunDirectory::HoldsRun(dir.Root())) {
        fmt::print(stderr, "error: {}\n", HoldsRunMessage(dir));
        return ExitError;
    }
    std::optional<ReplacedRun> replaced;  // --overwrite: the earlier run, until a checkpoint
    Prepared prepared;
    try {
        if (l.mode == StartMode::Fresh && opt.overwrite) {
            std::error_code ec;
            if (RunDirectory::HoldsRun(dir.Root()) || fs::exists(dir.Replaced(), ec)) {
                replaced.emplace(dir);
                prepared.replaced = &*replaced;
            }
        }
        prepared = Prepare(l, opt, dir, prepared);
        prepared.lockNote = lock->TakenOver();
        if (replaced) prepared.replacedNote = replaced->Note();
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}\n", ErrorText(e));
        return ExitError;
    }
    // A run that ends before its first checkpoint puts the earlier run back.
    const auto putBack = [&](int code) {
        if (replaced && !replaced->Done()) {
            const bool ok = replaced->Restore();
            fmt::print(stderr, "{}: {}\n", ok ? "note" : "error", replaced->Note());
            if (!ok && code == ExitOk) return ExitError;
        }
        return code;
    };
    auto line = std::make_shared<ConsoleLine>();
    std::shared_ptr<spdlog::logger> logger;
    try {
        logger = OpenRunLog(dir.Log().string(), l.mode == StartMode::Resume, opt.quiet, line);
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: cannot open {}: {}\n", dir.Log().string(), ErrorText(e));
        return putBack(ExitError);
    }
    int code = ExitError;
    {
        DefaultLoggerGuard defaultLogger(logger);
        try {
            code = DriveAndReport(l, opt, dir, *logger, line, prepared);
        } catch (const std::exception& e) {
            {
                std::lock_guard guard(line->mutex);
                line->EraseLocked();
            }
            logger->error("{}", ErrorText(e));
            if (!dir.ListCheckpoints().empty())
                logger->warn(
                    "the run's newest checkpoint is kept; once the cause is fixed, continue with: "
                    "nigori resume {}",
                    ShellQuote(dir.Root().string()));
        }
        logger->flush();
    }
    return putBack(code);
}

void SetThreads(const RunOptions& opt) {
    if (opt.threads > 0) omp_set_num_threads(opt.threads);
}

/// The newest checkpoint of dir that reads; the damaged newer ones are added to damaged.
std::optional<Checkpoint> NewestValidCheckpoint(const RunDirectory& dir, std::string& from,
                                                std::vector<std::string>& damaged) {
    const auto files = dir.ListCheckpoints();
    for (auto it = files.rbegin(); it != files.rend(); ++it) {
        try {
            Checkpoint ck = ReadCheckpointFile(it->path);
            from = it->path;
            return ck;
        } catch (const CheckpointError& e) {
            fmt::print(stderr, "warning: {}; {}\n", ErrorText(e),
                       std::next(it) != files.rend() ? "using the checkpoint before it"
                                                     : "no older checkpoint is left");
            damaged.push_back(it->path);
        }
    }
    return std::nullopt;
}

/// Whether the checkpoint's case c is the case of the run directory (its own
/// case.resolved.toml); prints why not. A missing or unreadable resolved case is a warning.
bool BelongsTo(const RunDirectory& dir, const Case& c, const std::string& from) {
    std::error_code ec;
    if (!fs::exists(dir.Resolved(), ec)) return true;
    try {
        const Case own = LoadCaseFile(dir.Resolved().string());
        const auto changes = DiffCases(own, c);
        const auto state = StateChanges(changes);
        if (own.name != c.name || !state.empty()) {
            fmt::print(stderr,
                       "error: {}: the checkpoint is from another case ('{}'): it differs from "
                       "{} ('{}') in {}; nothing was changed\n",
                       from, c.name, dir.Resolved().string(), own.name,
                       state.empty() ? std::string("name") : ListKeys(state));
            return false;
        }
        if (!changes.empty())
            fmt::print(stderr,
                       "warning: {} differs from the settings of {} in {}; the checkpoint's "
                       "settings are used\n",
                       dir.Resolved().string(), from, ListKeys(changes));
    } catch (const std::exception& e) {
        fmt::print(stderr, "warning: {}; the checkpoint's settings are used\n", ErrorText(e));
    }
    return true;
}

}  // namespace

std::string ErrorText(const std::exception& e) {
    if (dynamic_cast<const std::bad_alloc*>(&e) != nullptr)
        return "out of memory (std::bad_alloc): free memory, raise the process's limit (ulimit "
               "-v) or make the case smaller";
    return e.what();
}

std::string ShellQuote(const std::string& s) {
    const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char ch) {
        return std::isalnum(static_cast<unsigned char>(ch)) != 0 ||
               std::string_view("_./-+=:,@%").find(ch) != std::string_view::npos;
    });
    if (plain) return s;
    std::string out = "'";
    for (const char ch : s) out += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return out + "'";
}

int RunCase(const Case& c, const RunOptions& opt) {
    // Refused before the case is built (it may take long, or all the memory).
    if (const std::string busy = RunDirectoryLock::Busy(RunDirectory(opt.outDir)); !busy.empty()) {
        fmt::print(stderr, "error: {}\n", busy);
        return ExitError;
    }
    if (!opt.overwrite && RunDirectory::HoldsRun(opt.outDir)) {
        fmt::print(stderr, "error: {}\n", HoldsRunMessage(RunDirectory(opt.outDir)));
        return ExitError;
    }
    Launch l;
    l.mode = StartMode::Fresh;
    SetThreads(opt);
    const auto started = Clock::now();
    try {
        l.start = StartFromCase(c, opt.maxMemory);
    } catch (const std::exception& e) {  // e.g. std::bad_alloc for a huge case
        fmt::print(stderr, "error: {}: {} (case '{}'); nothing was changed\n", c.sourcePath,
                   ErrorText(e), c.name);
        return ExitError;
    }
    l.setupSeconds = Seconds(started);
    return Execute(l, opt);
}

int ResumeRun(const std::string& outDir, const RunOptions& options) {
    RunOptions opt = options;
    opt.outDir = outDir;
    const auto started = Clock::now();
    const RunDirectory dir(outDir);
    std::error_code ec;
    if (!fs::is_directory(dir.Root(), ec)) {
        fmt::print(stderr, "error: {}: not a directory (expected the OUT of an earlier run)\n",
                   outDir);
        return ExitError;
    }
    if (const std::string busy = RunDirectoryLock::Busy(dir); !busy.empty()) {
        fmt::print(stderr, "error: {}\n", busy);
        return ExitError;
    }
    const auto files = dir.ListCheckpoints();
    if (files.empty()) {
        fmt::print(stderr,
                   "error: {}: no checkpoints (checkpoint_<step>.ckpt) to resume from; start the "
                   "run again with nigori run\n",
                   dir.Checkpoints().string());
        return ExitError;
    }
    Launch l;
    l.mode = StartMode::Resume;
    const std::optional<Checkpoint> ck = NewestValidCheckpoint(dir, l.from, l.damaged);
    if (!ck) {
        fmt::print(stderr, "error: {}: no valid checkpoint to resume from ({} damaged)\n",
                   dir.Checkpoints().string(), files.size());
        return ExitError;
    }
    Case c;
    try {
        c = LoadCaseString(ck->caseText, l.from);
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}: its settings do not load: {}\n", l.from, ErrorText(e));
        return ExitError;
    }
    if (!BelongsTo(dir, c, l.from)) return ExitError;
    SetThreads(opt);
    try {
        l.start = StartFromCheckpoint(*ck, l.from, {}, opt.maxMemory);
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}; nothing was changed\n", ErrorText(e));
        return ExitError;
    }
    l.parent = l.start.inherited;
    if (l.parent) l.parentRun = RunDirectoryOf(l.parent->checkpoint);
    l.setupSeconds = Seconds(started);
    return Execute(l, opt);
}

int BranchRun(const std::string& checkpointPath, const std::vector<std::string>& overrides,
              const RunOptions& opt) {
    const auto started = Clock::now();
    if (opt.outDir.empty()) {
        fmt::print(stderr, "error: no output directory: pass -o OUT2\n");
        return ExitError;
    }
    if (!RunDirectory::IsNewOrEmpty(opt.outDir)) {
        fmt::print(stderr,
                   "error: {}: exists and is not an empty directory; a branch starts a new run "
                   "directory (nothing was changed)\n",
                   opt.outDir);
        return ExitError;
    }
    Checkpoint ck;
    try {
        ck = ReadCheckpointFile(checkpointPath);
    } catch (const CheckpointError& e) {
        fmt::print(stderr, "error: {}; {} was not created\n", ErrorText(e), opt.outDir);
        return ExitError;
    }
    const std::string absolute = fs::absolute(checkpointPath).lexically_normal().string();
    Launch l;
    l.mode = StartMode::Branch;
    l.from = checkpointPath;
    SetThreads(opt);
    try {
        l.start = StartFromCheckpoint(ck, absolute, overrides, opt.maxMemory);
    } catch (const StateKeysRefused& e) {
        for (const KeyChange& k : e.keys) {
            fmt::print(stderr,
                       "error: --set {}: describes the particle set of the checkpoint "
                       "(geometry, spacing, particle count), so a branch cannot change it (it "
                       "is {} in {}); change it in a new run (nigori run CASE --set ...)\n",
                       k.path, k.before.empty() ? "unset" : k.before, checkpointPath);
        }
        fmt::print(stderr, "error: refused: {}; {} was not created\n", ListKeys(e.keys),
                   opt.outDir);
        return ExitError;
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}; {} was not created\n", ErrorText(e), opt.outDir);
        return ExitError;
    }
    l.start.c.sourcePath = checkpointPath;
    l.parent = l.start.asParent;
    l.parentRun = RunDirectoryOf(absolute);
    l.setupSeconds = Seconds(started);
    return Execute(l, opt);
}

}  // namespace nigori

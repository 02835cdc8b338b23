#include "run.h"

#include <fmt/format.h>
#include <omp.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <regex>
#include <string_view>

#include "case/case_loader.h"
#include "core/simulation.h"
#include "io/checkpoint_files.h"
#include "io/deposit_writer.h"
#include "io/diagnostics_writer.h"
#include "io/field_writer.h"
#include "io/frame_writer.h"
#include "io/front_writer.h"
#include "io/lineage.h"
#include "io/output_schedule.h"
#include "io/progress.h"
#include "replay/checkpoint.h"

#ifndef NIGORI_VERSION
#define NIGORI_VERSION "unknown"
#endif

namespace nigori {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::atomic<bool> interruptRequested{false};
std::atomic<int> interruptSignal{0};
static_assert(std::atomic<bool>::is_always_lock_free);
static_assert(std::atomic<int>::is_always_lock_free);

extern "C" void OnInterrupt(int sig) {
    interruptRequested = true;
    interruptSignal = sig;
    std::signal(sig, SIG_DFL);  // a second Ctrl-C (or kill) ends the process at once
}

/// Installs the SIGINT and SIGTERM handlers for the duration of a run: the loop then stops
/// after the current step and writes a checkpoint.
class InterruptGuard {
  public:
    InterruptGuard() {
        interruptRequested = false;
        interruptSignal = 0;
        previousInt = std::signal(SIGINT, OnInterrupt);
        previousTerm = std::signal(SIGTERM, OnInterrupt);
    }
    ~InterruptGuard() {
        std::signal(SIGINT, previousInt);
        std::signal(SIGTERM, previousTerm);
    }
    InterruptGuard(const InterruptGuard&) = delete;
    InterruptGuard& operator=(const InterruptGuard&) = delete;

  private:
    void (*previousInt)(int) = SIG_DFL;
    void (*previousTerm)(int) = SIG_DFL;
};

double Seconds(Clock::time_point since) {
    return std::chrono::duration<double>(Clock::now() - since).count();
}

/// Forwards to a console sink after erasing the progress bar.
class BarAwareSink : public spdlog::sinks::sink {
  public:
    BarAwareSink(std::shared_ptr<spdlog::sinks::sink> inner_, std::shared_ptr<ConsoleLine> line_)
        : inner(std::move(inner_)), line(std::move(line_)) {}
    void log(const spdlog::details::log_msg& msg) override {
        std::lock_guard lock(line->mutex);
        line->EraseLocked();
        inner->log(msg);
        inner->flush();
    }
    void flush() override { inner->flush(); }
    void set_pattern(const std::string& pattern) override { inner->set_pattern(pattern); }
    void set_formatter(std::unique_ptr<spdlog::formatter> formatter) override {
        inner->set_formatter(std::move(formatter));
    }

  private:
    std::shared_ptr<spdlog::sinks::sink> inner;
    std::shared_ptr<ConsoleLine> line;
};

/// Makes a logger the default one while alive, then restores the previous default.
class DefaultLoggerGuard {
  public:
    explicit DefaultLoggerGuard(std::shared_ptr<spdlog::logger> logger)
        : previous(spdlog::default_logger()), current(std::move(logger)) {
        spdlog::set_default_logger(current);
    }
    ~DefaultLoggerGuard() {
        current->flush();
        spdlog::set_default_logger(previous);
    }
    DefaultLoggerGuard(const DefaultLoggerGuard&) = delete;
    DefaultLoggerGuard& operator=(const DefaultLoggerGuard&) = delete;

  private:
    std::shared_ptr<spdlog::logger> previous, current;
};

/// Removes field files of an earlier run in the same directory; returns how many.
int RemoveStaleFieldFiles(const fs::path& fieldsDir) {
    static const std::regex pattern(R"(fields_\d{8,}\.h5(\.tmp)?|fields\.xmf(\.tmp)?)");
    int removed = 0;
    for (const auto& entry : fs::directory_iterator(fieldsDir)) {
        if (entry.is_regular_file() &&
            std::regex_match(entry.path().filename().string(), pattern)) {
            fs::remove(entry.path());
            ++removed;
        }
    }
    return removed;
}

struct Paths {
    fs::path out, fields, checkpoints, log, diagnostics, resolved;
};

Paths MakePaths(const std::string& outDir) {
    Paths paths;
    paths.out = outDir;
    paths.fields = paths.out / "fields";
    paths.checkpoints = paths.out / "checkpoints";
    paths.log = paths.out / "run.log";
    paths.diagnostics = paths.out / "diagnostics.csv";
    paths.resolved = paths.out / "case.resolved.toml";
    return paths;
}

void WriteTextFile(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + path.string());
}

enum class StartMode {
    Fresh,   ///< nigori run: from the case's initial state
    Resume,  ///< nigori resume: continues a run in its own directory
    Branch   ///< nigori branch: a new run directory from another run's checkpoint
};

/// Everything a run starts from.
struct RunStart {
    StartMode mode = StartMode::Fresh;
    Case c;                                  ///< the run's settings
    std::unique_ptr<Simulation> sim;         ///< restored (Resume, Branch); Fresh: built by Drive
    std::string from;                        ///< the checkpoint it starts from (Resume, Branch)
    std::optional<CheckpointParent> parent;  ///< the run's parent, stored in its checkpoints
    std::string parentRun;                   ///< the parent's run directory ("" if unknown)
    std::vector<std::string> damaged;        ///< Resume: damaged newer checkpoints, set aside
    double setupSeconds = 0;                 ///< s spent before Drive (building, restoring)
};

/// What Execute did to the directory before the log existed.
struct Prepared {
    int staleFields = 0;
    int staleCheckpoints = 0;
    std::vector<std::string> movedAside;
    std::string lineageWarning;
};

const char* SignalName(int sig) {
    switch (sig) {
        case SIGINT:
            return "SIGINT";
        case SIGTERM:
            return "SIGTERM";
        default:
            return "a signal";
    }
}

int Drive(RunStart& start, const RunOptions& opt, const Paths& paths, spdlog::logger& log,
          const std::shared_ptr<ConsoleLine>& line, const Prepared& prepared) {
    const auto started = Clock::now();
    const Case& c = start.c;
    const bool resume = start.mode == StartMode::Resume;
    log.info("nigori {}: case '{}' from {}", NIGORI_VERSION, c.name, c.sourcePath);
    log.info("output directory {}", paths.out.string());
    if (prepared.staleFields > 0) {
        log.info("removed {} field file(s) of an earlier run from {}", prepared.staleFields,
                 paths.fields.string());
    }
    if (prepared.staleCheckpoints > 0) {
        log.info("removed {} checkpoint(s) of an earlier run from {}", prepared.staleCheckpoints,
                 paths.checkpoints.string());
    }
    for (const std::string& moved : prepared.movedAside) {
        log.warn("damaged checkpoint set aside as {}", moved);
    }
    if (!prepared.lineageWarning.empty()) log.warn("{}", prepared.lineageWarning);
    if (opt.threads > 0) omp_set_num_threads(opt.threads);
    log.info("OpenMP threads: {}", omp_get_max_threads());

    if (!start.sim) start.sim = std::make_unique<Simulation>(c.sim);
    Simulation& sim = *start.sim;
    if (resume) {
        log.info("resuming from {} (t = {} s, step {}, state {})", start.from, sim.Time(),
                 sim.StepCount(), HashText(sim.StateHash()));
    } else if (start.mode == StartMode::Branch) {
        log.info("branching from {} (t = {} s, step {}, state {})", start.from, sim.Time(),
                 sim.StepCount(), HashText(sim.StateHash()));
        if (start.parent) {
            for (const KeyChangeRecord& k : start.parent->changes) {
                log.info("  changed {}: {} -> {}", k.key, k.from.empty() ? "(unset)" : k.from,
                         k.to.empty() ? "(unset)" : k.to);
            }
            if (start.parent->changes.empty()) log.info("  settings unchanged");
        }
    }
    const double setupSeconds = start.setupSeconds + Seconds(started);
    const double tStart = sim.Time();
    const double tEnd = opt.until >= 0 ? opt.until : static_cast<double>(c.sim.time.end);
    log.info("{} particles ({} fluid), spacing {} m; simulating t = {} .. {} s (setup {:.2f} s)",
             sim.Particles().Size(), sim.NumFluid(), static_cast<double>(c.sim.particles.spacing),
             tStart, tEnd, setupSeconds);
    const Tolerance tol(c);
    if (tol.Reached(tStart, tEnd) && start.mode != StartMode::Fresh) {
        log.warn(
            "the run is already at t = {} s, not before the end time {} s; pass --until T to "
            "go on",
            tStart, tEnd);
    } else if (tEnd < tStart) {
        log.warn("end time {} s is before the start time {} s", tEnd, tStart);
    }

    OutputClock fieldClock(c.output.fieldEvery, tStart, tol);
    OutputClock diagClock(c.output.diagnosticsEvery, tStart, tol);
    OutputClock checkpointClock(c.output.checkpointEvery, tStart, tol);
    const double checkpointWallSeconds = 60 * static_cast<double>(c.output.checkpointWallMinutes);
    OutputClock frameClock(c.output.frameEvery, tStart, tol);

    FieldWriter fields(paths.fields.string());
    if (resume) {
        if (const int dropped = fields.DropAfter(sim.StepCount()); dropped > 0) {
            log.info("removed {} field file(s) after step {} (they are written again)", dropped,
                     sim.StepCount());
        }
        const std::size_t kept =
            DiagnosticsWriter::KeepRowsUpTo(paths.diagnostics.string(), sim.Time());
        log.info("diagnostics.csv: kept {} row(s) up to t = {} s, appending", kept, sim.Time());
    }
    DiagnosticsWriter diagnostics(
        paths.diagnostics.string(),
        resume ? DiagnosticsWriter::Mode::Append : DiagnosticsWriter::Mode::Create);
    std::unique_ptr<DepositWriter> deposits;
    if (sim.HasSediment())
        deposits = std::make_unique<DepositWriter>((paths.out / "deposit.csv").string(), resume,
                                                   sim.Time(), c.output.depositBinWidth);
    std::unique_ptr<FrontWriter> front;
    if (FrontWriter::ProbeIndex(sim.Settings()) >= 0)
        front =
            std::make_unique<FrontWriter>((paths.out / "front.csv").string(), resume, sim.Time());
    double outputSeconds = 0;
    std::int64_t lastFieldStep = -1, lastDiagStep = -1;
    int fieldFiles = 0;
    const auto writeFields = [&] {
        const auto t0 = Clock::now();
        fields.Write(sim.Particles(), sim.Time(), sim.StepCount());
        if (deposits) deposits->Write(sim);
        outputSeconds += Seconds(t0);
        lastFieldStep = sim.StepCount();
        ++fieldFiles;
        log.debug("fields: step {}, t = {} s -> {}", sim.StepCount(), sim.Time(),
                  FieldWriter::FileName(sim.StepCount()));
    };
    const auto writeDiagnostics = [&] {
        const auto t0 = Clock::now();
        Diagnostics d = sim.Diagnose();
        d.time = sim.Time();
        d.step = sim.StepCount();
        diagnostics.Write(d);
        if (front) front->Write(sim, d);
        outputSeconds += Seconds(t0);
        lastDiagStep = sim.StepCount();
    };

    const std::string caseText = ResolvedToml(c);
    // A resumed run starts from its own newest checkpoint; a branch's starting state is its
    // parent's, so a branch writes its own even when it takes no step.
    std::int64_t lastCheckpointStep = resume ? sim.StepCount() : -1;
    std::string newestCheckpoint = start.from;
    double newestCheckpointTime = tStart;
    auto lastCheckpointWall = Clock::now();
    int checkpointFiles = 0;
    const auto writeCheckpoint = [&](const char* why) {
        const auto t0 = Clock::now();
        const Checkpoint ck = CaptureCheckpoint(sim, caseText, start.parent);
        const fs::path path = paths.checkpoints / CheckpointFileName(sim.StepCount());
        WriteCheckpointFile(ck, path.string());
        const int pruned = PruneCheckpoints(paths.checkpoints.string(), c.output.checkpointKeep);
        outputSeconds += Seconds(t0);
        lastCheckpointStep = sim.StepCount();
        lastCheckpointWall = Clock::now();
        newestCheckpoint = path.string();
        newestCheckpointTime = sim.Time();
        ++checkpointFiles;
        log.debug("checkpoint ({}): step {}, t = {} s, state {} -> {}{}", why, sim.StepCount(),
                  sim.Time(), HashText(ck.stateHash), path.filename().string(),
                  pruned > 0 ? fmt::format(" ({} old one(s) removed)", pruned) : "");
    };
    std::unique_ptr<FrameWriter> frames;
    if (c.output.frameEvery > 0) {
        frames = std::make_unique<FrameWriter>(c, (paths.out / "frames").string(), tStart);
    }
    const auto writeFrame = [&] {
        const double before = frames->Seconds();
        frames->Write(sim.Particles(), sim.Time());
        outputSeconds += frames->Seconds() - before;
    };
    if (resume) {
        lastFieldStep = lastDiagStep = sim.StepCount();  // written by the run it continues
    } else {
        writeFields();
        writeDiagnostics();
        if (frames && std::abs(tStart - std::round(tStart / c.output.frameEvery) *
                                            c.output.frameEvery) <= tol(tStart)) {
            writeFrame();
        }
    }

    const bool tty = !opt.quiet && isatty(STDOUT_FILENO) == 1;
    const bool plain = !opt.quiet && !tty;
    std::unique_ptr<ProgressBar> bar;
    if (tty) bar = std::make_unique<ProgressBar>(line, tStart, tEnd);
    const double span = tEnd - tStart;
    int decile = 0;  // last reported tenth of the run
    const auto reportProgress = [&] {
        const int now =
            span > 0 ? static_cast<int>(std::floor(10 * (sim.Time() - tStart) / span + 1e-9)) : 10;
        if (now <= decile) return;
        decile = std::min(now, 10);
        const double wall = Seconds(started) - setupSeconds;
        const double done = sim.Time() - tStart;
        const double eta = done > 0 ? (tEnd - sim.Time()) * wall / done : 0.0;
        const std::string msg = fmt::format(
            "{:3d}%  t {:.6g}/{:.6g} s  step {}  dt {:.3e} s  ppe {}  wall {}  ETA {}", 10 * decile,
            sim.Time(), tEnd, sim.StepCount(), static_cast<double>(sim.LastDt()),
            sim.LastPpeIterations(), FormatDuration(wall), FormatDuration(eta));
        log.debug("progress {}", msg);  // run.log only
        if (plain) {
            std::lock_guard lock(line->mutex);
            fmt::print(stdout, "{}\n", msg);
            std::fflush(stdout);
        }
    };

    InterruptGuard interrupt;
    double stepSeconds = 0;  // wall time inside Simulation::Step
    std::int64_t steps = 0;
    double fluidParticleSteps = 0;
    std::int64_t notConverged = 0, notConvergedPending = 0;
    Clock::time_point lastConvergenceWarning{};
    bool stopped = false;
    const auto frontArrived = [&] {
        if (!opt.stopAtFront || sim.Counters().frontPassTime < 0) return false;
        log.info(
            "the front reached diagnostics.front_reference_x = {} m at t = {} s; stopping "
            "there (--stop-at-front)",
            c.sim.diagnostics.frontReferenceX, sim.Counters().frontPassTime);
        return true;
    };
    while (!interruptRequested) {
        const double t = sim.Time();
        if (tol.Reached(t, tEnd) || frontArrived()) break;
        const double target =
            std::min({tEnd, fieldClock.Next(), diagClock.Next(), frameClock.Next()});
        const std::int64_t stepsBefore = sim.StepCount();
        const auto stepStart = Clock::now();
        const StepStatus status = sim.Step(static_cast<Real>(target - t));
        stepSeconds += Seconds(stepStart);
        if (sim.StepCount() > stepsBefore) {
            ++steps;
            fluidParticleSteps += sim.NumFluid();
        }

        if ((status & (NonFinite | TimeStepTooSmall)) != 0) {
            if (bar) bar->Finish(sim);
            log.error("stopped at step {}, t = {} s: {}", sim.StepCount(), sim.Time(),
                      DescribeStepStatus(status));
            if (lastFieldStep != sim.StepCount()) writeFields();
            stopped = true;
            break;
        }
        if ((status & PressureNotConverged) != 0) {
            ++notConverged;
            ++notConvergedPending;
            if (Clock::now() - lastConvergenceWarning > std::chrono::seconds(10)) {
                if (notConverged == 1) {
                    log.warn("step {}, t = {} s: {} (residual {:.3e}); repeats are summarised",
                             sim.StepCount(), sim.Time(), DescribeStepStatus(status),
                             static_cast<double>(sim.LastPpeResidual()));
                } else {
                    log.warn(
                        "pressure not converged in {} more step(s), last at step {}, "
                        "t = {} s (residual {:.3e})",
                        notConvergedPending, sim.StepCount(), sim.Time(),
                        static_cast<double>(sim.LastPpeResidual()));
                }
                notConvergedPending = 0;
                lastConvergenceWarning = Clock::now();
            }
        }

        const double tn = sim.Time();
        if (diagClock.Due(tn)) {
            writeDiagnostics();
            diagClock.Advance(tn);
        }
        if (fieldClock.Due(tn)) {
            writeFields();
            fieldClock.Advance(tn);
        }
        if (frames && frameClock.Due(tn)) {
            writeFrame();
            frameClock.Advance(tn);
        }
        // Checkpoints never shorten a step: they are taken after the step that reaches their
        // time, so their settings do not change the trajectory.
        if (checkpointClock.Due(tn)) {
            writeCheckpoint("output.checkpoint_every");
            checkpointClock.Advance(tn);
        } else if (checkpointWallSeconds > 0 &&
                   Seconds(lastCheckpointWall) >= checkpointWallSeconds) {
            writeCheckpoint("output.checkpoint_wall_minutes");
        }
        if (bar) bar->Update(sim);
        reportProgress();
    }

    const bool interrupted = !stopped && interruptRequested;
    if (!stopped) {
        if (lastDiagStep != sim.StepCount()) writeDiagnostics();
        if (lastFieldStep != sim.StepCount()) writeFields();
        if (lastCheckpointStep != sim.StepCount())
            writeCheckpoint(interrupted ? "interrupt" : "end");
        if (bar) bar->Finish(sim);
        if (interrupted) {
            log.warn(
                "interrupted by {} at step {}, t = {} s; the current state was written to {}. "
                "Continue with: nigori resume {}",
                SignalName(interruptSignal), sim.StepCount(), sim.Time(), newestCheckpoint,
                ShellQuote(paths.out.string()));
        }
    } else if (!newestCheckpoint.empty()) {
        log.warn(
            "no checkpoint is written of a failed state; the newest is {} (t = {} s). To try "
            "again from there with a smaller time step: nigori branch {} -o OUT2 --set "
            "time.cfl={:g}",
            newestCheckpoint, newestCheckpointTime, ShellQuote(newestCheckpoint),
            static_cast<double>(c.sim.time.cfl) / 2);
    }

    // Summary.
    const double totalSeconds = Seconds(started);
    log.info(
        "{} steps, t = {} .. {} s, wall {:.2f} s (setup {:.2f} s, stepping {:.2f} s, "
        "output {:.2f} s)",
        steps, tStart, sim.Time(), totalSeconds, setupSeconds, stepSeconds, outputSeconds);
    if (stepSeconds > 0 && steps > 0) {
        log.info("{:.4g} fluid-particle-steps per second, {:.3g} ms per step",
                 fluidParticleSteps / stepSeconds, 1e3 * stepSeconds / static_cast<double>(steps));
    }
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
    if (frames) {
        log.info("{} frame(s) in {} ({:.2f} s, {:.1f}% of the run)", frames->Written(),
                 frames->Directory(), frames->Seconds(), 100 * frames->Seconds() / totalSeconds);
    }
    if (notConverged > 0)
        log.warn("pressure did not converge in {} of {} steps", notConverged, steps);
    log.info(
        "results in {}: fields/fields.xmf ({} snapshots written; open it in ParaView), "
        "diagnostics.csv, checkpoints/ ({} written), run.log, case.resolved.toml, lineage.toml",
        paths.out.string(), fieldFiles, checkpointFiles);
    if (stopped) return ExitStopped;
    return interrupted ? ExitInterrupted : ExitOk;
}

/// Prepares the directory, opens the log and drives the run.
int Execute(RunStart& start, const RunOptions& opt) {
    if (opt.outDir.empty()) {
        fmt::print(stderr, "error: no output directory given\n");
        return ExitError;
    }
    const Paths paths = MakePaths(opt.outDir);
    const bool resume = start.mode == StartMode::Resume;
    Prepared prepared;
    try {
        fs::create_directories(paths.fields);
        fs::create_directories(paths.checkpoints);
        if (start.mode == StartMode::Fresh) {
            prepared.staleFields = RemoveStaleFieldFiles(paths.fields);
            prepared.staleCheckpoints = RemoveCheckpoints(paths.checkpoints.string());
        }
        for (const std::string& damaged : start.damaged) {
            const std::string aside = damaged + ".damaged";
            fs::rename(damaged, aside);
            prepared.movedAside.push_back(aside);
        }
        Lineage lineage;
        lineage.run = opt.outDir;
        lineage.caseName = start.c.name;
        lineage.created = UtcNow();
        lineage.parent = start.parent;
        lineage.parentRun = start.parentRun;
        if (resume) {
            try {
                if (auto earlier = ReadLineage(paths.out.string())) lineage = std::move(*earlier);
            } catch (const std::exception& e) {
                prepared.lineageWarning = fmt::format("{}; writing it anew", e.what());
            }
            lineage.resumes.push_back({fs::path(start.from).filename().string(),
                                       static_cast<double>(start.sim->Time()),
                                       start.sim->StepCount(), UtcNow()});
        } else {
            WriteTextFile(paths.resolved, ResolvedToml(start.c));
        }
        WriteLineage(paths.out.string(), lineage);
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}\n", e.what());
        return ExitError;
    }

    auto line = std::make_shared<ConsoleLine>();
    std::shared_ptr<spdlog::logger> logger;
    try {
        auto fileSink =
            std::make_shared<spdlog::sinks::basic_file_sink_mt>(paths.log.string(), !resume);
        fileSink->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] %v");
        fileSink->set_level(spdlog::level::debug);
        auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
        auto consoleSink = std::make_shared<BarAwareSink>(console, line);
        consoleSink->set_pattern("%^%l%$: %v");
        consoleSink->set_level(opt.quiet ? spdlog::level::warn : spdlog::level::info);
        logger = std::make_shared<spdlog::logger>("nigori",
                                                  spdlog::sinks_init_list{fileSink, consoleSink});
        logger->set_level(spdlog::level::debug);
        logger->flush_on(spdlog::level::warn);
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: cannot open {}: {}\n", paths.log.string(), e.what());
        return ExitError;
    }
    DefaultLoggerGuard defaultLogger(logger);
    try {
        return Drive(start, opt, paths, *logger, line, prepared);
    } catch (const std::exception& e) {
        {
            std::lock_guard lock(line->mutex);
            line->EraseLocked();
        }
        logger->error("{}", e.what());
        return ExitError;
    }
}

/// "a, b and 3 more" for messages.
std::string ListKeys(const std::vector<KeyChange>& changes) {
    std::vector<std::string> keys;
    for (const KeyChange& k : changes) keys.push_back(k.path);
    if (keys.size() > 6) {
        const std::size_t more = keys.size() - 5;
        keys.resize(5);
        keys.push_back(fmt::format("{} more", more));
    }
    return fmt::format("{}", fmt::join(keys, ", "));
}

std::vector<KeyChange> StateChanges(const std::vector<KeyChange>& changes) {
    std::vector<KeyChange> state;
    for (const KeyChange& k : changes) {
        if (k.describesState) state.push_back(k);
    }
    return state;
}

}  // namespace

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
    RunStart start;
    start.mode = StartMode::Fresh;
    start.c = c;
    return Execute(start, opt);
}

int ResumeRun(const std::string& outDir, const RunOptions& options) {
    RunOptions opt = options;
    opt.outDir = outDir;
    const auto started = Clock::now();
    const Paths paths = MakePaths(outDir);
    std::error_code ec;
    if (!fs::is_directory(paths.out, ec)) {
        fmt::print(stderr, "error: {}: not a directory (expected the OUT of an earlier run)\n",
                   outDir);
        return ExitError;
    }
    const auto files = ListCheckpoints(paths.checkpoints.string());
    if (files.empty()) {
        fmt::print(stderr,
                   "error: {}: no checkpoints (checkpoint_<step>.ckpt) to resume from; start the "
                   "run again with nigori run\n",
                   paths.checkpoints.string());
        return ExitError;
    }
    RunStart start;
    start.mode = StartMode::Resume;
    std::optional<Checkpoint> ck;
    for (auto it = files.rbegin(); it != files.rend(); ++it) {
        try {
            ck = ReadCheckpointFile(it->path);
            start.from = it->path;
            break;
        } catch (const CheckpointError& e) {
            fmt::print(stderr, "warning: {}; {}\n", e.what(),
                       std::next(it) != files.rend() ? "using the checkpoint before it"
                                                     : "no older checkpoint is left");
            start.damaged.push_back(it->path);
        }
    }
    if (!ck) {
        fmt::print(stderr, "error: {}: no valid checkpoint to resume from ({} damaged)\n",
                   paths.checkpoints.string(), files.size());
        return ExitError;
    }
    try {
        start.c = LoadCaseString(ck->caseText, start.from);
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}: its settings do not load: {}\n", start.from, e.what());
        return ExitError;
    }
    // The checkpoint must belong to this run directory.
    if (fs::exists(paths.resolved, ec)) {
        try {
            const Case own = LoadCaseFile(paths.resolved.string());
            const auto changes = DiffCases(own, start.c);
            const auto state = StateChanges(changes);
            if (own.name != start.c.name || !state.empty()) {
                fmt::print(stderr,
                           "error: {}: the checkpoint is from another case ('{}'): it differs "
                           "from {} ('{}') in {}; nothing was changed\n",
                           start.from, start.c.name, paths.resolved.string(), own.name,
                           state.empty() ? std::string("name") : ListKeys(state));
                return ExitError;
            }
            if (!changes.empty()) {
                fmt::print(stderr,
                           "warning: {} differs from the settings of {} in {}; the "
                           "checkpoint's settings are used\n",
                           paths.resolved.string(), start.from, ListKeys(changes));
            }
        } catch (const std::exception& e) {
            fmt::print(stderr, "warning: {}; the checkpoint's settings are used\n", e.what());
        }
    }
    if (opt.threads > 0) omp_set_num_threads(opt.threads);
    try {
        start.sim = std::make_unique<Simulation>(start.c.sim);
        RestoreCheckpoint(*ck, *start.sim, start.from);
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}; nothing was changed\n", e.what());
        return ExitError;
    }
    start.parent = ck->parent;
    if (start.parent) start.parentRun = RunDirectoryOf(start.parent->checkpoint);
    start.setupSeconds = Seconds(started);
    return Execute(start, opt);
}

int BranchRun(const std::string& checkpointPath, const std::vector<std::string>& overrides,
              const RunOptions& opt) {
    const auto started = Clock::now();
    if (opt.outDir.empty()) {
        fmt::print(stderr, "error: no output directory: pass -o OUT2\n");
        return ExitError;
    }
    std::error_code ec;
    if (fs::exists(opt.outDir, ec) &&
        (!fs::is_directory(opt.outDir, ec) || !fs::is_empty(opt.outDir, ec))) {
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
        fmt::print(stderr, "error: {}; {} was not created\n", e.what(), opt.outDir);
        return ExitError;
    }
    RunStart start;
    start.mode = StartMode::Branch;
    start.from = checkpointPath;
    std::vector<KeyChange> changes;
    try {
        const Case base = LoadCaseString(ck.caseText, checkpointPath);
        start.c = LoadCaseString(ck.caseText, checkpointPath, overrides);
        changes = DiffCases(base, start.c);
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}; {} was not created\n", e.what(), opt.outDir);
        return ExitError;
    }
    if (const auto state = StateChanges(changes); !state.empty()) {
        for (const KeyChange& k : state) {
            fmt::print(stderr,
                       "error: --set {}: describes the particle set of the checkpoint "
                       "(geometry, spacing, particle count), so a branch cannot change it (it "
                       "is {} in {}); change it in a new run (nigori run CASE --set ...)\n",
                       k.path, k.before.empty() ? "unset" : k.before, checkpointPath);
        }
        fmt::print(stderr, "error: refused: {}; {} was not created\n", ListKeys(state), opt.outDir);
        return ExitError;
    }
    if (opt.threads > 0) omp_set_num_threads(opt.threads);
    try {
        start.sim = std::make_unique<Simulation>(start.c.sim);
        RestoreCheckpoint(ck, *start.sim, checkpointPath);
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}; {} was not created\n", e.what(), opt.outDir);
        return ExitError;
    }
    CheckpointParent parent;
    const fs::path absolute = fs::absolute(checkpointPath).lexically_normal();
    parent.checkpoint = absolute.string();
    parent.stateHash = ck.stateHash;
    parent.fileHash = ck.checksum;
    parent.time = static_cast<double>(ck.counters.time);
    parent.step = ck.counters.step;
    for (const KeyChange& k : changes) parent.changes.push_back({k.path, k.before, k.after});
    start.parent = std::move(parent);
    start.parentRun = RunDirectoryOf(absolute.string());
    start.setupSeconds = Seconds(started);
    return Execute(start, opt);
}

}  // namespace nigori

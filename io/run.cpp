#include "run.h"

#include <fmt/format.h>
#include <omp.h>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <regex>

#include "case/case_loader.h"
#include "core/simulation.h"
#include "diagnostics_writer.h"
#include "field_writer.h"
#include "frame_writer.h"

#ifndef NIGORI_VERSION
#define NIGORI_VERSION "unknown"
#endif

namespace nigori {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

constexpr int ExitOk = 0;
constexpr int ExitError = 1;
constexpr int ExitStopped = 2;
constexpr int ExitInterrupted = 130;

std::atomic<bool> interruptRequested{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void OnSigint(int) {
    interruptRequested = true;
    std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}

/// Installs the SIGINT handler for the duration of a run.
class SigintGuard {
  public:
    SigintGuard() {
        interruptRequested = false;
        previous = std::signal(SIGINT, OnSigint);
    }
    ~SigintGuard() { std::signal(SIGINT, previous); }
    SigintGuard(const SigintGuard&) = delete;
    SigintGuard& operator=(const SigintGuard&) = delete;

  private:
    void (*previous)(int) = SIG_DFL;
};

double Seconds(Clock::time_point since) {
    return std::chrono::duration<double>(Clock::now() - since).count();
}

/// "42s", "12m05s", "3h04m".
std::string FormatDuration(double s) {
    if (!std::isfinite(s) || s < 0) return "--";
    const auto total = static_cast<long long>(std::llround(s));
    if (total < 60) return fmt::format("{}s", total);
    if (total < 3600) return fmt::format("{}m{:02d}s", total / 60, total % 60);
    return fmt::format("{}h{:02d}m", total / 3600, (total % 3600) / 60);
}

/// The line the progress bar occupies on stdout, shared with the console log sink so that a
/// log message first erases the bar.
struct ConsoleLine {
    std::mutex mutex;
    bool barShown = false;

    void EraseLocked() {
        if (barShown) {
            std::fputs("\r\x1b[2K", stdout);
            std::fflush(stdout);
            barShown = false;
        }
    }
};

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

/// One-line progress bar on a terminal, redrawn with '\r' at most ten times a second.
class ProgressBar {
  public:
    ProgressBar(std::shared_ptr<ConsoleLine> line_, double tStart_, double tEnd_)
        : line(std::move(line_)), tStart(tStart_), tEnd(tEnd_), started(Clock::now()) {}

    void Update(const Simulation& sim, bool force = false) {
        const auto now = Clock::now();
        if (!force && now - lastDraw < std::chrono::milliseconds(100)) return;
        lastDraw = now;
        const double t = sim.Time();
        const double span = tEnd - tStart;
        const double frac = span > 0 ? std::clamp((t - tStart) / span, 0.0, 1.0) : 1.0;
        const double wall = Seconds(started);
        const double eta = t > tStart ? (tEnd - t) * wall / (t - tStart)
                                      : std::numeric_limits<double>::quiet_NaN();
        const std::string text =
            fmt::format(" {:3.0f}%  t {:.5g}/{:.5g} s  step {}  dt {:.2e} s  ppe {}  ETA {}",
                        100 * frac, t, tEnd, sim.StepCount(), static_cast<double>(sim.LastDt()),
                        sim.LastPpeIterations(), FormatDuration(eta));
        const int columns = TerminalColumns();
        const int barWidth = std::clamp(columns - 72, 10, 30);  // fixed per terminal width
        const int filled = static_cast<int>(std::floor(frac * barWidth));
        std::string out = "\r[" + std::string(static_cast<std::size_t>(filled), '#') +
                          std::string(static_cast<std::size_t>(barWidth - filled), '-') + "]" +
                          text;
        // Never wrap: a wrapped line cannot be redrawn with '\r'.
        if (static_cast<int>(out.size()) > columns) out.resize(static_cast<std::size_t>(columns));
        std::lock_guard lock(line->mutex);
        std::fputs("\r\x1b[2K", stdout);
        std::fputs(out.c_str(), stdout);
        std::fflush(stdout);
        line->barShown = true;
    }

    /// Draw the final state and end the line.
    void Finish(const Simulation& sim) {
        Update(sim, true);
        std::lock_guard lock(line->mutex);
        std::fputs("\n", stdout);
        std::fflush(stdout);
        line->barShown = false;
    }

  private:
    static int TerminalColumns() {
        winsize ws{};
        if (ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) return ws.ws_col;
        return 80;
    }

    std::shared_ptr<ConsoleLine> line;
    double tStart, tEnd;
    Clock::time_point started;
    Clock::time_point lastDraw{};
};

/// Output times every * k, k = 1, 2, ...; an output is due once t is within tol of it.
/// every <= 0 means no intermediate outputs.
class OutputClock {
  public:
    OutputClock(double every_, double tStart, double tol_) : every(every_), tol(tol_) {
        Advance(tStart);
    }
    double Next() const {
        return every > 0 ? static_cast<double>(k) * every : std::numeric_limits<double>::infinity();
    }
    bool Due(double t) const { return t >= Next() - tol; }
    void Advance(double t) {
        if (every <= 0) return;
        k = std::max<std::int64_t>(k, static_cast<std::int64_t>(std::floor((t + tol) / every)) + 1);
        while (static_cast<double>(k) * every <= t + tol) ++k;
    }

  private:
    double every, tol;
    std::int64_t k = 1;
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
    fs::path out, fields, log, diagnostics, resolved;
};

int Drive(const Case& c, const RunOptions& opt, const Paths& paths, spdlog::logger& log,
          const std::shared_ptr<ConsoleLine>& line, int staleRemoved) {
    const auto started = Clock::now();
    log.info("nigori {}: case '{}' from {}", NIGORI_VERSION, c.name, c.sourcePath);
    log.info("output directory {}", paths.out.string());
    if (staleRemoved > 0) {
        log.info("removed {} field file(s) of an earlier run from {}", staleRemoved,
                 paths.fields.string());
    }
    if (opt.threads > 0) omp_set_num_threads(opt.threads);
    log.info("OpenMP threads: {}", omp_get_max_threads());

    Simulation sim(c.sim);
    const double setupSeconds = Seconds(started);
    const double tStart = sim.Time();
    const double tEnd = opt.until >= 0 ? opt.until : static_cast<double>(c.sim.time.end);
    log.info("{} particles ({} fluid), spacing {} m; simulating t = {} .. {} s (setup {:.2f} s)",
             sim.Particles().Size(), sim.NumFluid(), static_cast<double>(c.sim.particles.spacing),
             tStart, tEnd, setupSeconds);
    if (tEnd < tStart) log.warn("end time {} s is before the start time {} s", tEnd, tStart);

    // Output times closer than this count as reached: a rounding-sized remainder is not worth
    // a step (Simulation accepts capped steps below time.min_dt, so any larger one is taken).
    double scale = std::max(tEnd - tStart, 0.0);
    for (const double every :
         {static_cast<double>(c.output.fieldEvery), static_cast<double>(c.output.diagnosticsEvery),
          static_cast<double>(c.output.frameEvery)}) {
        if (every > 0) scale = std::min(scale, every);
    }
    const double tol = std::max(
        1e-9 * scale, 16 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(tEnd)));
    OutputClock fieldClock(c.output.fieldEvery, tStart, tol);
    OutputClock diagClock(c.output.diagnosticsEvery, tStart, tol);
    OutputClock frameClock(c.output.frameEvery, tStart, tol);

    FieldWriter fields(paths.fields.string());
    DiagnosticsWriter diagnostics(paths.diagnostics.string());
    double outputSeconds = 0;
    std::int64_t lastFieldStep = -1, lastDiagStep = -1;
    int fieldFiles = 0;
    const auto writeFields = [&] {
        const auto t0 = Clock::now();
        fields.Write(sim.Particles(), sim.Time(), sim.StepCount());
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
        outputSeconds += Seconds(t0);
        lastDiagStep = sim.StepCount();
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
    writeFields();
    writeDiagnostics();
    if (frames &&
        std::abs(tStart - std::round(tStart / c.output.frameEvery) * c.output.frameEvery) <= tol) {
        writeFrame();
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

    SigintGuard sigint;
    double stepSeconds = 0;  // wall time inside Simulation::Step
    std::int64_t steps = 0;
    double fluidParticleSteps = 0;
    std::int64_t notConverged = 0, notConvergedPending = 0;
    Clock::time_point lastConvergenceWarning{};
    bool stopped = false;
    while (!interruptRequested) {
        const double t = sim.Time();
        if (t >= tEnd - tol) break;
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
        if (frameClock.Due(tn)) {
            writeFrame();
            frameClock.Advance(tn);
        }
        if (bar) bar->Update(sim);
        reportProgress();
    }

    const bool interrupted = !stopped && interruptRequested;
    if (!stopped) {
        if (lastDiagStep != sim.StepCount()) writeDiagnostics();
        if (lastFieldStep != sim.StepCount()) writeFields();
        if (bar) bar->Finish(sim);
        if (interrupted) {
            log.warn("interrupted at step {}, t = {} s; the current state was written",
                     sim.StepCount(), sim.Time());
        }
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
        "diagnostics.csv, run.log, case.resolved.toml",
        paths.out.string(), fieldFiles);
    if (stopped) return ExitStopped;
    return interrupted ? ExitInterrupted : ExitOk;
}

}  // namespace

int RunCase(const Case& c, const RunOptions& opt) {
    if (opt.outDir.empty()) {
        fmt::print(stderr, "error: no output directory given\n");
        return ExitError;
    }
    Paths paths;
    paths.out = opt.outDir;
    paths.fields = paths.out / "fields";
    paths.log = paths.out / "run.log";
    paths.diagnostics = paths.out / "diagnostics.csv";
    paths.resolved = paths.out / "case.resolved.toml";

    int staleRemoved = 0;
    try {
        fs::create_directories(paths.fields);
        staleRemoved = RemoveStaleFieldFiles(paths.fields);
        std::ofstream toml(paths.resolved, std::ios::binary | std::ios::trunc);
        toml << ResolvedToml(c);
        toml.flush();
        if (!toml) throw std::runtime_error("cannot write " + paths.resolved.string());
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}\n", e.what());
        return ExitError;
    }

    auto line = std::make_shared<ConsoleLine>();
    std::shared_ptr<spdlog::logger> logger;
    try {
        auto fileSink =
            std::make_shared<spdlog::sinks::basic_file_sink_mt>(paths.log.string(), true);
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
        return Drive(c, opt, paths, *logger, line, staleRemoved);
    } catch (const std::exception& e) {
        {
            std::lock_guard lock(line->mutex);
            line->EraseLocked();
        }
        logger->error("{}", e.what());
        return ExitError;
    }
}

}  // namespace nigori

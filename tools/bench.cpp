// nigori_bench: cost per time step of the dam break at several resolutions (--turbid: with
// sediment and k-epsilon).
//
// Loads cases/dambreak_ko1996.toml (or --case), sets particles.spacing so the column holds
// about 3 k, 13 k and 50 k fluid particles, runs warm-up steps, then times a fixed number of
// steps and prints ms per step, fluid-particle-steps per second, the split by stage, the
// mean PPE iterations and the peak memory (resident set) per particle; --samples N repeats
// each size N times from a fresh simulation and prints the median.
#include <fmt/format.h>
#include <omp.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>

#include "bench_render.h"
#include "bench_serve.h"
#include "case/case_loader.h"
#include "core/sediment/grain_classes.h"
#include "core/simulation.h"
#include "run/thread_governor.h"
#include "tune_malloc.h"

namespace {

/// The process's peak resident set so far, bytes (getrusage; Linux reports kB).
double PeakRssBytes() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return 1024.0 * static_cast<double>(u.ru_maxrss);
}

/// --contended: ms per step at 1 thread and at `threads` (0: one per core) with one busy
/// competitor process, the thread count governed between steps as in a run.
int Contended(const std::string& casePath, const std::vector<std::string>& sets,
              const std::vector<int>& columns, int warmup, int steps, int threads) {
    using namespace nigori;
    const int many = threads > 0 ? threads : omp_get_num_procs();
    const BusyProcess rival;
    fmt::print("one CPU-bound competitor (pid {}) on {} cores\n", rival.Pid(), omp_get_num_procs());
    fmt::print("{:>7} {:>14} {:>14} {:>8} {:>22}\n", "fluid", "1 thread ms",
               fmt::format("{} threads ms", many), "ratio", "ungoverned ms (ratio)");
    for (int c : columns) {
        std::vector<std::string> o = sets;
        o.push_back(fmt::format("particles.spacing={:.17g}", 0.146 / c));
        const Case cs = LoadCaseFile(casePath, o);
        double ms[3] = {0, 0, 0};
        int nf = 0;
        for (int k = 0; k < 3; ++k) {
            omp_set_num_threads(k == 0 ? 1 : many);
            const bool governed = k < 2;
            Simulation sim(cs.sim);
            ThreadGovernor governor(k == 0 ? 1 : many, omp_get_num_procs());
            auto t0 = std::chrono::steady_clock::now();
            for (int w = 0; w < warmup + steps; ++w) {
                if (w == warmup) t0 = std::chrono::steady_clock::now();
                if (governed) governor.BeforeStep();
                sim.Step();
            }
            ms[k] = 1e3 *
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                    steps;
            nf = sim.NumFluid();
        }
        fmt::print("{:>7} {:>14.2f} {:>14.2f} {:>8.2f} {:>14.2f} ({:.2f})\n", nf, ms[0], ms[1],
                   ms[1] / ms[0], ms[2], ms[2] / ms[0]);
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace nigori;
    CLI::App app{
        "nigori_bench: per-stage cost of the dam-break time step at 3k, 13k and 50k "
        "fluid particles"};
    std::string casePath = std::string(NIGORI_SOURCE_DIR) + "/cases/dambreak_ko1996.toml";
    std::vector<int> columns = {40, 80, 160};
    int warmup = 100, steps = 50, threads = 0;
    std::vector<std::string> sets;
    bool turbid = false;
    app.add_option("--case", casePath, "case file (a column of width 0.146 m is assumed)");
    app.add_option("--columns", columns, "particles across the column width L (40 80 160)");
    app.add_option("--warmup", warmup, "steps before timing");
    app.add_option("--steps", steps, "timed steps");
    app.add_option("--threads", threads, "OpenMP threads (0: default)");
    app.add_option("--set", sets, "KEY=VALUE case override");
    app.add_flag("--turbid", turbid,
                 "turbid column: concentration 0.1, sediment.model = model_2, k-epsilon, "
                 "pick-up on (prints the sediment + turbulence share of the step)");
    int samples = 1;
    app.add_option("--samples", samples,
                   "time each size this many times, each a fresh simulation with the same "
                   "warm-up and timed steps, and print the median (the spread beside it): the "
                   "figure to compare on a shared machine, whose load moves single runs by "
                   "10-20 %")
        ->check(CLI::PositiveNumber);
    int classes = 0;
    app.add_option("--classes", classes,
                   "with --turbid: this many grain-size classes (log-normal around d50 = 110 um, "
                   "sigma_g = 1.3, equal mass) instead of one grain size");
    bool render = false;
    int renderParticles = 100000, repeat = 10;
    app.add_flag("--render", render,
                 "Time headless frames instead (1280x720, ~100 k particles): ms per stage "
                 "(render, interpolate, readback, PNG encode) and one in-run frame against one "
                 "time step at ~13 k particles");
    app.add_option("--render-particles", renderParticles,
                   "--render: fluid particles of the synthetic frame");
    app.add_option("--repeat", repeat, "--render: timed frames per mode");
    bool contended = false;
    bool serveBench = false;
    double phase = 20, fps = 5;
    int rounds = 2;
    app.add_flag("--serve", serveBench,
                 "cost of nigori serve's live view: steps per second without a client and with "
                 "one asking for 1280x720 frames at --fps (one --columns, default 224: ~100 k "
                 "fluid particles)");
    app.add_option("--phase", phase, "--serve: seconds of each phase");
    app.add_option("--rounds", rounds, "--serve: phases with and without a client, each");
    app.add_option("--fps", fps, "--serve: frames per second asked for");
    app.add_flag("--contended", contended,
                 "Time each size with 1 thread and with --threads (default: one per core) while "
                 "one CPU-bound process competes, threads governed as in nigori run "
                 "(run/thread_governor.h); prints both and their ratio");
    CLI11_PARSE(app, argc, argv);
    if (classes >= 2 && !turbid) {
        fmt::print(stderr,
                   "nigori_bench: --classes needs --turbid (the dam break has no sediment)\n");
        return 2;
    }
    TuneMalloc();
    if (threads > 0) omp_set_num_threads(threads);
    if (turbid) {
        for (const char* o : {"fluid.0.concentration=0.1", "sediment.model=model_2",
                              "turbulence.model=k_epsilon", "sediment.pickup.enabled=true"})
            sets.insert(sets.begin(), o);
    }
    if (render) {
        RenderBenchOptions r;
        r.casePath = casePath;
        r.sets = sets;
        r.particles = renderParticles;
        r.repeat = repeat;
        return RenderBench(r);
    }

    if (serveBench) {
        const int c = app.count("--columns") > 0 ? columns.front() : 224;
        return nigori::bench::ServeBenchmark(casePath, sets, c, phase, rounds, 1280, 720, fps,
                                             threads);
    }
    if (contended) return Contended(casePath, sets, columns, warmup, steps, threads);
    fmt::print("{:>7} {:>8} {:>9} {:>12} {:>8} | {}\n", "fluid", "total", "ms/step",
               "fluid-steps/s", "ppe-it", "stage seconds (share)");
    double prevMs = 0, prevN = 0;
    for (int c : columns) {
        std::vector<std::string> o = sets;
        o.push_back(fmt::format("particles.spacing={:.17g}", 0.146 / c));
        Case cs = LoadCaseFile(casePath, o);
        if (classes >= 2) cs.sim.sediment.classes = LognormalClasses(110e-6, 1.3, classes);
        // One sample: a fresh simulation, warm-up, timed steps (every sample takes the same
        // steps, so they differ by the machine's load only).
        struct Sample {
            double wall = 0;
            long iterations = 0;
            StageTimers timers;
        };
        std::vector<Sample> runs;
        int nf = 0;
        std::size_t total = 0;
        for (int r = 0; r < samples; ++r) {
            Simulation sim(cs.sim);
            for (int k = 0; k < warmup; ++k) sim.Step();
            sim.Timers().Reset();
            Sample one;
            const auto t0 = std::chrono::steady_clock::now();
            for (int k = 0; k < steps; ++k) {
                sim.Step();
                one.iterations += sim.LastPpeIterations();
            }
            one.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            one.timers = sim.Timers();
            runs.push_back(one);
            nf = sim.NumFluid();
            total = sim.Particles().Size();
        }
        std::vector<Sample> sorted = runs;
        std::sort(sorted.begin(), sorted.end(),
                  [](const Sample& a, const Sample& b) { return a.wall < b.wall; });
        const Sample& median = sorted[sorted.size() / 2];
        const double wall = median.wall;
        const double ms = 1e3 * wall / steps;
        std::string split;
        for (int s = 0; s < static_cast<int>(Stage::Count); ++s) {
            const double sec = median.timers.seconds[static_cast<std::size_t>(s)];
            split += fmt::format("{} {:.3f} ({:.0f}%)  ", StageName(static_cast<Stage>(s)), sec,
                                 100 * sec / wall);
        }
        fmt::print("{:>7} {:>8} {:>9.2f} {:>12.3g} {:>8.1f} | {}\n", nf, total, ms,
                   nf * steps / wall, double(median.iterations) / steps, split);
        if (samples > 1) {
            std::string all;
            for (const Sample& r : runs) all += fmt::format(" {:.2f}", 1e3 * r.wall / steps);
            fmt::print("        median of {} samples; ms/step of each:{} (spread {:.0f} %)\n",
                       samples, all, 100 * (sorted.back().wall - sorted.front().wall) / wall);
        }
        const double extra = median.timers.seconds[static_cast<std::size_t>(Stage::Turbulence)] +
                             median.timers.seconds[static_cast<std::size_t>(Stage::Sediment)];
        if (extra > 0)
            fmt::print("        turbulence + sediment: {:.1f}% of the step\n", 100 * extra / wall);
        // Sizes run in the order given, so after the largest so far the peak is its own (plus
        // the process's few MB, which dominate below about 50 k particles).
        const double rss = PeakRssBytes();
        fmt::print(
            "        peak memory {:.0f} MB: {:.2f} kB per particle, {:.2f} kB per fluid "
            "particle\n",
            rss / 1048576, rss / 1024 / static_cast<double>(total), rss / 1024 / nf);
        if (prevN > 0)
            fmt::print("        cost growth exponent from {} to {} particles: {:.2f}\n", prevN, nf,
                       std::log(ms / prevMs) / std::log(nf / prevN));
        prevMs = ms;
        prevN = nf;
    }
    return 0;
}

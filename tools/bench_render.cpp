#include "bench_render.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>

#include "case/case_loader.h"
#include "core/simulation.h"
#include "render/frame_renderer.h"
#include "render/png_io.h"

namespace nigori {

namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point t0) {
    return 1e3 * std::chrono::duration<double>(Clock::now() - t0).count();
}

double Median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

/// About n fluid particles filling a 0.5 m x 0.28 m box (16:9, so they fill the frame) over
/// a floor of wall and dummy layers, jittered off the lattice as in a run, with a plume-like
/// concentration and a swirling velocity.
ParticleArrays Synthetic(int n, double& d0) {
    const double W = 0.5, H = 0.28;
    d0 = std::sqrt(W * H / n);
    const int nx = static_cast<int>(W / d0), ny = static_cast<int>(H / d0);
    std::mt19937 random(12345);
    std::uniform_real_distribution<double> jitter(-0.15 * d0, 0.15 * d0);
    ParticleArrays p;
    for (int j = -4; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
            const double x = (i + 0.5) * d0, y = (j + 0.5) * d0;
            if (j < 0) {
                p.Add(Vec2(x, y), j == -1 ? ParticleType::Wall : ParticleType::Dummy, 1000, 1);
                p.normal.back() = Vec2(0, 1);
                continue;
            }
            p.Add(Vec2(x + jitter(random), y + jitter(random)), ParticleType::Fluid, 1000, 0);
            const double r2 = (x - 0.15) * (x - 0.15) + (y - 0.05) * (y - 0.05);
            p.c.back() =
                static_cast<Real>(0.3 * std::exp(-r2 / 0.01) * (1 + 0.2 * std::sin(60 * x)));
            p.u.back() = Vec2(static_cast<Real>(-(y - 0.14)), static_cast<Real>(x - 0.25));
        }
    }
    return p;
}

struct StageTimes {
    std::vector<double> prepare, render, interpolate, readback, decorate, total;
    void Add(const render::FrameTimings& t, double totalMs) {
        prepare.push_back(1e3 * t.prepare);
        render.push_back(1e3 * t.render);
        interpolate.push_back(1e3 * t.interpolate);
        readback.push_back(1e3 * t.readback);
        decorate.push_back(1e3 * t.decorate);
        total.push_back(totalMs);
    }
};

}  // namespace

int RenderBench(const RenderBenchOptions& o) {
    double d0 = 0;
    const ParticleArrays p = Synthetic(o.particles, d0);
    std::size_t fluid = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) fluid += p.Type(i) == ParticleType::Fluid;
    fmt::print("synthetic tank: {} particles ({} fluid), spacing {:.3g} mm\n", p.Size(), fluid,
               1e3 * d0);
    auto t0 = Clock::now();
    render::FrameRenderer renderer;
    render::FrameOptions f;
    f.width = o.width;
    f.height = o.height;
    f.spacing = d0;
    fmt::print("{}x{} px frames, median of {} (ms):\n", o.width, o.height, o.repeat);
    fmt::print("{:>14} {:>8} {:>8} {:>11} {:>9} {:>9} {:>8}\n", "mode", "prepare", "render",
               "interpolate", "readback", "decorate", "total");
    std::vector<std::pair<std::string, render::Image>> frames;  // the last of each mode
    for (const auto& [name, style, field] :
         {std::tuple{"discs", render::FrameStyle::Discs, "velocity"},
          std::tuple{"interpolated", render::FrameStyle::Interpolated, "concentration"}}) {
        f.style = style;
        f.field = field;
        StageTimes s;
        frames.emplace_back(name, renderer.Render(p, 1.0, f));  // first: shaders, buffers
        for (int k = 0; k < o.repeat; ++k) {
            t0 = Clock::now();
            frames.back().second = renderer.Render(p, 1.0, f);
            s.Add(renderer.Timings(), Ms(t0));
        }
        fmt::print("{:>14} {:8.1f} {:8.1f} {:11.1f} {:9.1f} {:9.1f} {:8.1f}\n", name,
                   Median(s.prepare), Median(s.render), Median(s.interpolate), Median(s.readback),
                   Median(s.decorate), Median(s.total));
    }

    const std::string png = fmt::format("/tmp/nigori_bench_{}.png", getpid());
    fmt::print("PNG encode (median of {}):\n", o.repeat);
    for (const auto& [name, img] : frames) {
        for (const int level : {render::DefaultPngLevel, 3, 6}) {
            std::vector<double> ms;
            for (int k = 0; k < o.repeat; ++k) {
                t0 = Clock::now();
                render::WritePng(img, png, level);
                ms.push_back(Ms(t0));
            }
            fmt::print("  {:>12} frame, zlib level {}{}: {:6.1f} ms, {:.2f} MB\n", name, level,
                       level == render::DefaultPngLevel ? " (used)" : "       ", Median(ms),
                       std::filesystem::file_size(png) / 1e6);
        }
    }
    std::filesystem::remove(png);

    // In-run frames: one frame of the default size against one time step.
    std::vector<std::string> stepSets = o.sets;
    stepSets.push_back(fmt::format("particles.spacing={:.17g}", 0.146 / o.stepColumns));
    const Case cs = LoadCaseFile(o.casePath, stepSets);
    Simulation run(cs.sim);
    render::FrameOptions g;
    g.field = "concentration";
    g.spacing = static_cast<double>(cs.sim.particles.spacing);
    std::vector<double> frame;
    renderer.Render(run.Particles(), 0, g);
    for (int k = 0; k < o.repeat; ++k) {
        t0 = Clock::now();
        const render::Image img = renderer.Render(run.Particles(), 0, g);
        render::WritePng(img, png);
        frame.push_back(Ms(t0));
    }
    std::filesystem::remove(png);
    for (int k = 0; k < 5; ++k) run.Step();
    t0 = Clock::now();
    for (int k = 0; k < o.steps; ++k) run.Step();
    const double stepMs = Ms(t0) / o.steps;
    fmt::print(
        "in-run frame ({}x{}, {} fluid particles, render + PNG): {:.1f} ms; one time step: {:.1f} "
        "ms, so a frame costs {:.2f} steps; frames every 0.1 s stay under 10 % of the run while "
        "0.1 s of simulated time takes more than {:.0f} steps\n",
        g.width, g.height, run.NumFluid(), Median(frame), stepMs, Median(frame) / stepMs,
        10 * Median(frame) / stepMs);
    return 0;
}

}  // namespace nigori

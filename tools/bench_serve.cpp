#include "bench_serve.h"

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "serve/live_session.h"
#include "serve/server.h"
// After Eigen (through the headers above): httplib.h brings resolv.h, whose _res macro breaks
// Eigen's products.
#include <httplib.h>

namespace nigori::bench {

namespace {

using Clock = std::chrono::steady_clock;
using json = nlohmann::json;

double Seconds(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}

struct Progress {
    std::int64_t step = 0;
    double copyMs = 0;  ///< the last copy of the particles for a frame
    int fluid = 0;
};

Progress Now(serve::LiveSession& live) {
    std::uint64_t v = 0;
    const json s = json::parse(live.State(v));
    Progress p;
    for (const json& b : s["branches"]) {
        if (!b["current"].get<bool>()) continue;
        p.step = b["step"].get<std::int64_t>();
        p.fluid = b["fluid"].get<int>();
    }
    p.copyMs = s.value("momentCopyMs", 0.0);
    return p;
}

}  // namespace

int ServeBenchmark(const std::string& casePath, const std::vector<std::string>& sets, int columns,
                   double phaseSeconds, int rounds, int width, int height, double fps,
                   int threads) {
    serve::LiveOptions lo;
    lo.source = casePath;
    lo.overrides = sets;
    lo.overrides.push_back(fmt::format("particles.spacing={:.17g}", 0.146 / columns));
    lo.threads = threads;
    fmt::print("loading {} at {} columns ...\n", casePath, columns);
    std::fflush(stdout);
    serve::LiveSession live(lo);
    serve::ServerOptions so;
    so.port = 0;
    serve::Server server(live, so);
    std::thread serving([&] { server.Serve(); });
    live.Submit("run until 1e6");
    // Warm up: the first steps (the initial pressure, the neighbour lists).
    while (Now(live).step < 3) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    fmt::print("{} fluid particles; phases of {} s, frames {}x{} at {} per second\n",
               Now(live).fluid, phaseSeconds, width, height, fps);
    fmt::print(
        "client: none; page (the same view: a frame is drawn anew when the state has "
        "stepped, else the last one is sent again); panning (a new view every frame); "
        "state (/api/state only, at the same rate). Each client phase lies between two "
        "without one, and is compared with their mean (the step's cost drifts as the "
        "flow evolves)\n");
    fmt::print("{:>5} {:>8} {:>9} {:>7} {:>7} {:>8} {:>7} {:>8} {:>8}\n", "phase", "client",
               "steps/s", "fps", "drawn/s", "draw ms", "png ms", "copy ms", "trip ms");
    const char* kinds[4] = {"none", "page", "panning", "state"};
    double cost[4] = {0, 0, 0, 0};
    int phases[4] = {0, 0, 0, 0};
    double previousNone = -1, pending = -1;
    int pendingKind = 0;
    for (int r = 0; r < 6 * rounds + 1; ++r) {
        const int kind = r % 2 == 0 ? 0 : 1 + (r / 2) % 3;
        std::atomic<bool> done{false};
        int frames = 0, drawn = 0;
        double drawMs = 0, pngMs = 0, tripMs = 0;
        std::thread viewer;
        if (kind > 0) {
            viewer = std::thread([&] {
                httplib::Client c("127.0.0.1", server.Port());
                c.set_read_timeout(60, 0);
                auto next = Clock::now();
                for (int k = 0; !done; ++k) {
                    // The dam-break tank, shifted by a millimetre a frame when panning.
                    const double dx = kind == 2 ? 1e-3 * (k % 50) : 0;
                    const std::string path =
                        kind == 3 ? std::string("/api/state")
                                  : fmt::format(
                                        "/api/frame.png?w={}&h={}&field=velocity&view={},"
                                        "{},-0.02,0.46",
                                        width, height, -0.02 + dx, 0.604 + dx);
                    const auto t0 = Clock::now();
                    const auto res = c.Get(path.c_str());
                    const auto t1 = Clock::now();
                    if (res && res->status == 200) {
                        ++frames;
                        tripMs += 1e3 * Seconds(t0, t1);
                        if (kind != 3 && res->get_header_value("X-Nigori-Cached") == "0") {
                            ++drawn;
                            drawMs +=
                                1e3 * std::stod(res->get_header_value("X-Nigori-Draw-Seconds"));
                            pngMs += 1e3 * std::stod(res->get_header_value("X-Nigori-Png-Seconds"));
                        }
                    }
                    next += std::chrono::microseconds(static_cast<long>(1e6 / fps));
                    std::this_thread::sleep_until(next);
                }
            });
        }
        // The rate from the moments steps end (the state is polled every 20 ms), so a phase
        // of 25 steps is not off by a step's share.
        const auto t0 = Clock::now();
        Progress p1 = Now(live);
        std::int64_t firstStep = -1, lastStep = -1, seen = p1.step;
        Clock::time_point firstAt{}, lastAt{};
        while (Seconds(t0, Clock::now()) < phaseSeconds) {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            p1 = Now(live);
            if (p1.step != seen) {
                seen = p1.step;
                if (firstStep < 0) {
                    firstStep = seen;
                    firstAt = Clock::now();
                }
                lastStep = seen;
                lastAt = Clock::now();
            }
        }
        const auto t1 = Clock::now();
        done = true;
        if (viewer.joinable()) viewer.join();
        const double span = Seconds(t0, t1);
        const double stepsPerSecond =
            lastStep > firstStep
                ? static_cast<double>(lastStep - firstStep) / Seconds(firstAt, lastAt)
                : 0.0;
        if (kind == 0) {
            if (pending >= 0 && previousNone > 0) {
                cost[pendingKind] += 1 - pending / (0.5 * (previousNone + stepsPerSecond));
                ++phases[pendingKind];
            }
            previousNone = stepsPerSecond;
            pending = -1;
        } else {
            pending = stepsPerSecond;
            pendingKind = kind;
        }
        fmt::print("{:>5} {:>8} {:>9.3f} {:>7.2f} {:>7.2f} {:>8.1f} {:>7.1f} {:>8.2f} {:>8.1f}\n",
                   r + 1, kinds[kind], stepsPerSecond, frames / span, drawn / span,
                   drawn ? drawMs / drawn : 0.0, drawn ? pngMs / drawn : 0.0,
                   kind > 0 ? p1.copyMs : 0.0, frames ? tripMs / frames : 0.0);
        std::fflush(stdout);
    }
    live.Pause();
    server.Stop();
    serving.join();
    for (int kind = 1; kind < 4; ++kind) {
        fmt::print(
            "{}: costs {:.1f} % of the stepping rate (mean of {} phases against the "
            "phases around them)\n",
            kinds[kind], 100 * cost[kind] / std::max(1, phases[kind]), phases[kind]);
    }
    return 0;
}

}  // namespace nigori::bench

#include "run/progress.h"

#include <fmt/format.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/simulation.h"

namespace nigori {

std::string FormatDuration(double s) {
    if (!std::isfinite(s) || s < 0) return "--";
    const auto total = static_cast<long long>(std::llround(s));
    if (total < 60) return fmt::format("{}s", total);
    if (total < 3600) return fmt::format("{}m{:02d}s", total / 60, total % 60);
    return fmt::format("{}h{:02d}m", total / 3600, (total % 3600) / 60);
}

void ProgressBar::Update(const Simulation& sim, bool force) {
    const auto now = Clock::now();
    if (!force && now - lastDraw < std::chrono::milliseconds(100)) return;
    lastDraw = now;
    const double t = sim.Time();
    const double span = tEnd - tStart;
    const double frac = span > 0 ? std::clamp((t - tStart) / span, 0.0, 1.0) : 1.0;
    const double wall = std::chrono::duration<double>(now - started).count();
    const double eta =
        t > tStart ? (tEnd - t) * wall / (t - tStart) : std::numeric_limits<double>::quiet_NaN();
    const std::string text =
        fmt::format(" {:3.0f}%  t {:.5g}/{:.5g} s  step {}  dt {:.2e} s  ppe {}  ETA {}",
                    100 * frac, t, tEnd, sim.StepCount(), static_cast<double>(sim.LastDt()),
                    sim.LastPpeIterations(), FormatDuration(eta));
    const int columns = TerminalColumns();
    const int barWidth = std::clamp(columns - 72, 10, 30);  // fixed per terminal width
    const int filled = static_cast<int>(std::floor(frac * barWidth));
    std::string out = "\r[" + std::string(static_cast<std::size_t>(filled), '#') +
                      std::string(static_cast<std::size_t>(barWidth - filled), '-') + "]" + text;
    // Never wrap: a wrapped line cannot be redrawn with '\r'.
    if (static_cast<int>(out.size()) > columns) out.resize(static_cast<std::size_t>(columns));
    std::lock_guard lock(line->mutex);
    std::fputs("\r\x1b[2K", stdout);
    std::fputs(out.c_str(), stdout);
    std::fflush(stdout);
    line->barShown = true;
}

void ProgressBar::Finish(const Simulation& sim) {
    Update(sim, true);
    std::lock_guard lock(line->mutex);
    std::fputs("\n", stdout);
    std::fflush(stdout);
    line->barShown = false;
}

int ProgressBar::TerminalColumns() {
    winsize ws{};
    if (ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) return ws.ws_col;
    return 80;
}

}  // namespace nigori

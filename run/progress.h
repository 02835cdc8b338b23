#pragma once
/// The one-line progress display of long commands (nigori run, the shell's run): a bar on a
/// terminal redrawn with '\r', and the line it occupies, shared with log output that must
/// erase it first.
#include <chrono>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>

namespace nigori {

class Simulation;

/// "42s", "12m05s", "3h04m"; "--" for a negative or non-finite time (s).
std::string FormatDuration(double s);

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

/// One-line progress bar on a terminal, redrawn with '\r' at most ten times a second.
class ProgressBar {
  public:
    ProgressBar(std::shared_ptr<ConsoleLine> line_, double tStart_, double tEnd_)
        : line(std::move(line_)), tStart(tStart_), tEnd(tEnd_), started(Clock::now()) {}

    /// Redraw with the state of sim (unless drawn less than 0.1 s ago and not forced).
    void Update(const Simulation& sim, bool force = false);
    /// Draw the final state and end the line.
    void Finish(const Simulation& sim);

  private:
    using Clock = std::chrono::steady_clock;
    static int TerminalColumns();

    std::shared_ptr<ConsoleLine> line;
    double tStart, tEnd;
    Clock::time_point started;
    Clock::time_point lastDraw{};
};

}  // namespace nigori

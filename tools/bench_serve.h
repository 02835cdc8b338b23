#pragma once
/// nigori_bench --serve: what watching a run from a browser costs the simulation (issue 18).
#include <string>
#include <vector>

namespace nigori::bench {

/// Runs the case (with sets and particles.spacing = 0.146 / columns) in a live session behind
/// a server on 127.0.0.1, and alternates phases of phaseSeconds without a client and with one
/// that asks for width x height frames at fps; prints steps per second of each phase, their
/// ratio, and the cost of a frame by stage (the copy of the particles on the session's thread,
/// drawing and PNG on the frame thread, the round trip). Returns the exit status.
int ServeBenchmark(const std::string& casePath, const std::vector<std::string>& sets, int columns,
                   double phaseSeconds, int rounds, int width, int height, double fps, int threads);

}  // namespace nigori::bench

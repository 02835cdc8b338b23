#pragma once
// Internal to the shell: the session's branch records and the helpers its two source files
// (session.cpp: loading, running, branching, saving; session_inspect.cpp: looking at a
// branch) share.
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "io/lineage.h"
#include "run/driver.h"
#include "run/outputs.h"
#include "shell/session.h"

namespace nigori::shell {

using Clock = std::chrono::steady_clock;

struct Session::Branch {
    std::string name;
    Case c;
    std::unique_ptr<Simulation> sim;
    std::string origin;              ///< where it came from, for branches and run.log
    std::string fromBranch;          ///< the branch it was made from ("" for a load)
    std::string fromCheckpoint;      ///< the in-session checkpoint it was made from
    std::vector<KeyChange> changes;  ///< settings changed against its source
    /// Recorded in its checkpoints and in lineage.toml by save: the checkpoint file it was
    /// loaded from, or the in-session state it was branched from.
    std::optional<CheckpointParent> parent;
    std::vector<RecordedRow> rows;  ///< diagnostics at output times since the branch began
    std::vector<std::string> log;   ///< what the session did on it (run.log of save)
};

struct Session::Stored {
    std::string name;
    std::string branch;  ///< the branch it was taken of
    std::string file;    ///< also written there ("" if only in memory)
    Checkpoint ck;
};

/// What Advance did: the driver's result and the wall time it took.
struct Session::RunResult : DriveResult {
    double wall = 0;  ///< s
};

namespace detail {

/// s since t0.
double Since(Clock::time_point t0);
/// A number argument ("0.5" or "0.5s"); what names it in the message. Throws CommandError.
double Number(const std::string& text, const std::string& what);
/// Throws CommandError with the command's usage unless lo <= a.size() <= hi.
void NeedArgs(const std::vector<std::string>& a, std::size_t lo, std::size_t hi,
              const std::string& command);
/// "probe.0.position" -> "probe[0].position" (the path form of CaseValues).
std::string NormalKey(const std::string& key);
/// A setting's value for messages: "(unset)" for none.
std::string ValueText(const std::string& v);

}  // namespace detail

template <typename... T>
void Session::Print(const char* format, const T&... args) const {
    fmt::print(opt.out, fmt::runtime(format), args...);
    std::fflush(opt.out);
}

}  // namespace nigori::shell

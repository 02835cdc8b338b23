#pragma once
/// What `nigori serve` serves: a live session (live_session.h) or a run directory that another
/// process is writing (watch_source.h). The server (server.h) sees only this interface; every
/// method may be called from any of its threads at once, and none of them waits for the
/// simulation longer than its timeout, so a slow or vanished client never holds it up.
#include <chrono>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/particles.h"

namespace nigori::serve {

/// A request the source refuses (read-only, too many queued commands, an unknown branch);
/// status is the HTTP status to answer with.
class Refused : public std::runtime_error {
  public:
    Refused(int status_, const std::string& what) : std::runtime_error(what), status(status_) {}
    int status;
};

/// The particles of one moment of a branch, copied between two steps: what a frame and the
/// deposit profile are made of.
struct Moment {
    ParticleArrays particles;
    std::string branch;
    double time = 0;  ///< s
    std::int64_t step = 0;
    double spacing = 0;           ///< m, d0
    double smoothingRatio = 1.2;  ///< h / d0
    double rhoS = 2650;           ///< kg/m^3, grain density (deposit mass)
    Vec2 gravity{0, -9.81};       ///< m/s^2 (which walls are bed)
};

/// What became of one command.
struct CommandOutcome {
    std::uint64_t id = 0;
    std::string line;
    enum class State { Queued, Running, Done, Failed, Dropped } state = State::Queued;
    std::string output;  ///< what it printed (the error message last when it failed)
};

/// JSON text of j; bytes that are not UTF-8 (a client's, a file name's) become U+FFFD instead
/// of an exception.
inline std::string Dump(const nlohmann::json& j) {
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

/// "queued", "running", "done", "failed", "dropped" (the page's and the API's word).
inline const char* StateName(CommandOutcome::State s) {
    switch (s) {
        case CommandOutcome::State::Queued:
            return "queued";
        case CommandOutcome::State::Running:
            return "running";
        case CommandOutcome::State::Done:
            return "done";
        case CommandOutcome::State::Failed:
            return "failed";
        case CommandOutcome::State::Dropped:
            return "dropped";
    }
    return "";
}

class Source {
  public:
    virtual ~Source() = default;

    /// Whether every request that changes the state is refused (--read-only, --watch).
    virtual bool ReadOnly() const = 0;

    /// The state as JSON text (see docs/serve.md: branches, checkpoints, the console, what
    /// runs), and its version, which grows with every change.
    virtual std::string State(std::uint64_t& version) = 0;

    /// Waits until the version passes seen, or the timeout; returns the version then.
    virtual std::uint64_t WaitForChange(std::uint64_t seen, std::chrono::milliseconds timeout) = 0;

    /// diagnostics.csv text of a branch ("" for the current one): its header and the rows
    /// from row `from` (0-based) on. Throws Refused(404) for an unknown branch.
    virtual std::string Rows(const std::string& branch, std::size_t from) = 0;

    /// The newest moment of the current branch, asked for afresh and waited for up to wait
    /// (an older one when the step takes longer); null before there is any.
    virtual std::shared_ptr<const Moment> Latest(std::chrono::milliseconds wait) = 0;

    /// The settable keys of the current branch as JSON (path, value, unit, type, allowed,
    /// description): what the branch form is built from.
    virtual std::string Keys() = 0;

    /// Queues a shell command line (shell/session.h) and returns its number. Throws Refused
    /// (403 read-only, 429 too many queued).
    virtual std::uint64_t Submit(const std::string& line) = 0;

    /// Waits until command id has finished (done, failed or dropped) or the timeout passed;
    /// returns what is known of it then. Throws Refused(404) for an unknown or forgotten id.
    virtual CommandOutcome Wait(std::uint64_t id, std::chrono::milliseconds timeout) = 0;

    /// The movie of a branch ("" for the current one) at fps, encoded now from its frames;
    /// returns the MP4 file's bytes. Throws Refused(404) when it has no frames.
    virtual std::string Movie(const std::string& branch, double fps) = 0;

    /// The server stops: every wait ends now (and a running command after its step).
    virtual void Shutdown() = 0;

    /// Stops a running command after its current step and drops the queued ones. Throws
    /// Refused(403) when read-only.
    virtual void Pause() = 0;
};

}  // namespace nigori::serve

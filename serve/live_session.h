#pragma once
/// A live session for `nigori serve`: the shell's Session (shell/session.h) on a thread of its
/// own, fed with command lines from a queue. So the page and the shell are two faces of one
/// session object: a button on the page sends the command the shell would run, with the same
/// checks, messages and state hashes.
///
/// The session's thread publishes what the page reads: after every command, and during a run
/// every 100 ms of wall time (the JSON state, the branches' diagnostics rows), and a copy of
/// the current branch's particles between two steps when a frame asks for one. The server's
/// threads only ever read those copies, so a slow client never holds up a step, and a frame is
/// drawn while the simulation steps on.
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "serve/source.h"

namespace nigori::shell {
class Session;
}

namespace nigori::serve {

class FrameRecorder;

struct LiveOptions {
    std::string source;                  ///< case, checkpoint or run directory (load SRC)
    std::vector<std::string> overrides;  ///< KEY=VALUE of load
    int threads = 0;                     ///< OpenMP threads of the session; 0: the default
    bool readOnly = false;               ///< refuse every command (--read-only)
    std::size_t maxQueued = 32;          ///< commands waiting at most (Submit: 429 beyond)
    /// Where the branches' frames are drawn for their movies (recorder.h); none: no movies.
    FrameRecorder* recorder = nullptr;
};

class LiveSession final : public Source {
  public:
    /// Starts the session's thread and loads options.source into branch "main". Throws
    /// std::runtime_error with the load's message if it fails.
    explicit LiveSession(LiveOptions options);
    /// Stops a running command after its step and ends the thread.
    ~LiveSession() override;
    LiveSession(const LiveSession&) = delete;
    LiveSession& operator=(const LiveSession&) = delete;

    bool ReadOnly() const override { return opt.readOnly; }
    std::string State(std::uint64_t& version) override;
    std::uint64_t WaitForChange(std::uint64_t seen, std::chrono::milliseconds timeout) override;
    std::string Rows(const std::string& branch, std::size_t from) override;
    std::shared_ptr<const Moment> Latest(std::chrono::milliseconds wait) override;
    std::string Keys() override;
    std::uint64_t Submit(const std::string& line) override;
    void Pause() override;
    void Shutdown() override;
    std::string Movie(const std::string& branch, double fps) override;

    CommandOutcome Wait(std::uint64_t id, std::chrono::milliseconds timeout) override;

  private:
    struct BranchRows {
        std::string header;
        std::vector<std::string> lines;
        std::uint64_t epoch = 0;   ///< grows when rows other than appended ones change
        std::size_t consumed = 0;  ///< the branch's rows (RecordedRow) taken so far
    };

    void Work();        ///< the session's thread
    void Stepped();     ///< after every step of a run (SessionOptions::stepped)
    void TakeMoment();  ///< copies the current branch's particles (session thread)
    /// Hands the branches (all, or the current one) that stand at a frame time to the
    /// recorder (session thread).
    void RecordFrames(bool all);
    /// Builds the state (session thread); all: hashes and every branch's rows. A finished
    /// state other than Running ends the running command with it (and error, if it failed).
    void Publish(bool all, CommandOutcome::State finished = CommandOutcome::State::Running,
                 const std::string& error = "");
    void Append(const char* text, std::size_t n);  ///< session output (fopencookie)
    static ssize_t CookieWrite(void* self, const char* buf, std::size_t n);

    LiveOptions opt;
    std::unique_ptr<shell::Session> session;  ///< made and used on the session's thread only
    std::FILE* out = nullptr;                 ///< the session's output stream

    std::mutex m;
    std::condition_variable wake;     ///< the session's thread: a command or a moment wanted
    std::condition_variable changed;  ///< readers: a new version, moment or finished command
    bool stop = false;
    bool pause = false;  ///< polled between steps
    std::deque<std::shared_ptr<CommandOutcome>> queue;
    std::deque<std::shared_ptr<CommandOutcome>> history;  ///< the last commands, oldest first
    std::shared_ptr<CommandOutcome> running;
    std::uint64_t nextId = 1;
    std::uint64_t version = 0;
    std::string state = "{}";
    std::string keys = "[]";
    std::map<std::string, BranchRows> rows;
    std::string currentBranch;
    bool momentWanted = false;
    std::uint64_t stateSerial = 0;   ///< grows with every step and command
    std::uint64_t momentSerial = 0;  ///< stateSerial when the moment was taken
    std::shared_ptr<const Moment> moment;
    double momentCopyMs = 0;  ///< the last copy's wall time
    std::chrono::steady_clock::time_point lastPublish{};
    std::map<std::string, std::string> hashes;  ///< session thread: after the last command
    std::map<std::string, double> recorded;     ///< session thread: the last frame's time
    std::thread worker;
};

}  // namespace nigori::serve

#pragma once
/// The state behind `nigori shell`: live simulations held in memory as named branches (the
/// first one is "main"), in-memory checkpoints, and the commands that act on them. No
/// terminal here (console.h reads the lines); every command's output goes to one stream,
/// and a command that cannot be done throws CommandError with what to fix, leaving the
/// session as it was.
///
/// Determinism: `run` and `step` cap their steps at the output times of the case (fields,
/// diagnostics, frames) and at the end time, as `nigori run` does (run/driver.h), and
/// a branch is made by checkpoint and restore, as `nigori branch` does. So a branch run in
/// the shell to time T has the state hash of `nigori branch CKPT --set ... --until T`, and
/// Ctrl-C, which stops between steps, never changes the trajectory. Stopping a run at a time
/// that is not an output time adds one capped step there.
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "case/case.h"
#include "case/case_loader.h"
#include "core/simulation.h"
#include "replay/checkpoint.h"
#include "run/outputs.h"

namespace nigori {
namespace render {
class FrameRenderer;
}

namespace shell {

/// A command that cannot be done; what() says why and what to do instead.
class CommandError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

/// One command of the shell, for help and completion.
struct CommandInfo {
    std::string name;     ///< "run"
    std::string usage;    ///< "run DURATION | run until TIME | run"
    std::string summary;  ///< one line
    std::string details;  ///< several lines, for help COMMAND and nigori shell --help
    /// What the arguments are, for completion: "" none, "file", "key", "field", "branch",
    /// "command".
    std::string complete;
};

/// The commands, in help order.
const std::vector<CommandInfo>& Commands();

/// `help` (all commands, one line each) or `help COMMAND` (its usage and details). Throws
/// CommandError for an unknown command.
std::string HelpText(const std::string& command = "");

/// Every command with its usage and details (the footer of nigori shell --help).
std::string FullHelp();

/// The words of a command line: split at blanks; '...' and "..." quote; # starts a comment.
/// Throws CommandError for an unterminated quote.
std::vector<std::string> SplitWords(const std::string& line);

class Session;

struct SessionOptions {
    std::FILE* out = stdout;  ///< command output
    int threads = 0;          ///< OpenMP threads; 0 keeps the default
    bool progress = false;    ///< draw a progress bar during run (out is a terminal)
    /// Polled between steps: true stops a run (Ctrl-C). May be empty.
    std::function<bool()> interrupted;
    /// Called after every step of run and step, on the thread that runs the command (nigori
    /// serve publishes the state from here). May be empty.
    std::function<void(const Session&)> stepped;
};

/// A read-only look at one branch, for front ends other than the console (nigori serve). The
/// pointers stay valid until the next command; read them only on the thread that runs the
/// commands, or inside SessionOptions::stepped.
struct BranchView {
    std::string name;
    std::string origin;              ///< where it came from (a case, a checkpoint file, a branch)
    std::string fromBranch;          ///< the branch it was made from; "" for a loaded one
    std::string fromCheckpoint;      ///< the in-session checkpoint it was made from; "" if none
    std::vector<KeyChange> changes;  ///< settings changed against its source
    bool current = false;
    const Case* c = nullptr;
    const Simulation* sim = nullptr;
    const std::vector<RecordedRow>* rows = nullptr;  ///< diagnostics at output times
};

/// One in-memory checkpoint of the session.
struct CheckpointView {
    std::string name;
    std::string branch;  ///< the branch it was taken of
    std::string file;    ///< also written there ("" if only in memory)
    double time = 0;     ///< s
    std::int64_t step = 0;
    std::uint64_t stateHash = 0;
};

class Session {
  public:
    explicit Session(SessionOptions options);
    ~Session();
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    /// Runs one command line (blank lines and comments do nothing). Returns false for quit.
    /// Throws CommandError.
    bool Execute(const std::string& line);

    /// Whether the last run or step was stopped by an interrupt.
    bool LastRunInterrupted() const { return lastInterrupted; }
    /// Name of the current branch, "" before anything is loaded.
    std::string CurrentBranch() const;
    std::vector<std::string> BranchNames() const;
    /// Every branch, by name (see BranchView for when its pointers are valid).
    std::vector<BranchView> BranchViews() const;
    /// Every in-memory checkpoint, by name.
    std::vector<CheckpointView> CheckpointViews() const;

  private:
    struct Branch;
    struct Stored;  ///< an in-memory checkpoint
    struct RunResult;

    using Args = std::vector<std::string>;
    void Load(const Args& a);
    void Run(const Args& a);
    void StepCommand(const Args& a);
    void Status(const Args& a);
    void Get(const Args& a);
    void Set(const Args& a);
    void Probe(const Args& a);
    void Stats(const Args& a);
    void Render(const Args& a);
    void CheckpointCommand(const Args& a);
    void Checkpoints(const Args& a);
    void Restore(const Args& a);
    void BranchCommand(const Args& a);
    void Branches(const Args& a);
    void Switch(const Args& a);
    void Diff(const Args& a);
    void Save(const Args& a);

    Branch& Current();
    Branch& Find(const std::string& name);
    /// Advances the current branch to tEnd (s; infinite: no end) or by maxSteps (< 0: no
    /// limit), whichever comes first, or until interrupted.
    RunResult Advance(double tEnd, std::int64_t maxSteps, bool bar);
    void Report(const RunResult& r);
    /// The case text with overrides applied; state-describing changes refused.
    Case ChangedCase(const Case& base, const std::string& sourceName, const Args& overrides,
                     const std::string& what, std::vector<KeyChange>& changes) const;
    void Record(Branch& b);  ///< appends a diagnostics row of b's current state
    template <typename... T>
    void Print(const char* format, const T&... args) const;

    SessionOptions opt;
    std::map<std::string, std::unique_ptr<Branch>> branches;
    std::string current;
    std::map<std::string, std::unique_ptr<Stored>> stored;
    std::unique_ptr<render::FrameRenderer> renderer;
    bool lastInterrupted = false;
};

}  // namespace shell
}  // namespace nigori

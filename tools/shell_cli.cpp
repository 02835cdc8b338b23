#include "shell_cli.h"

#include <cstdlib>
#include <string>

#include "run/threads.h"
#include "shell/session.h"

namespace nigori::cli {

namespace {

constexpr const char* ShellIntro =
    R"(A console over live simulations held in memory. SRC (a case file, a checkpoint or a run
directory, as for the load command) is loaded into the branch "main". Run it for a while,
stop it with Ctrl-C without losing the session, look at numbers, render a frame, change
settings, checkpoint, branch, switch between branches and carry on; no display is needed.

Input: on a terminal, GNU readline (line editing, history in ~/.nigori_history, Tab
completes commands, case keys and field names); an error prints a message and the session
goes on. With commands piped on stdin the same, without a prompt; the exit status is then 1
if any command failed. --script FILE runs the file's commands and stops at the first error
(exit status 1, the message names FILE:LINE). Words are split at blanks; '...' or "..."
quote; # starts a comment.

)";

constexpr const char* ShellExamples = R"(
Determinism: run and step land on the output times of the case as nigori run does, and a
branch is made by checkpoint and restore as nigori branch makes one, so a branch run in the
shell gives the state hash of nigori branch from the same checkpoint with the same --set.
A run stopped at a time that is not an output time (or by step N) takes one capped step
there; Ctrl-C stops between steps and changes nothing.

Example session:
  nigori shell cases/dambreak_ko1996.toml
  nigori main> run 0.2
  nigori main> status
  nigori main> checkpoint before
  nigori main> branch fine time.cfl=0.05
  nigori main> switch fine
  nigori fine> run until 0.4
  nigori fine> render fine.png --field velocity
  nigori fine> diff main fine
  nigori fine> save runs/fine
  nigori fine> quit
  nigori shell --script session.txt cases/turbid_lock.toml

Exit status: 0 done; 1 an error in a script, a failed command on piped input, or a SRC that
does not load; 130 a script interrupted by Ctrl-C.)";

}  // namespace

CLI::App* AddShellCommand(CLI::App& app, shell::ConsoleOptions& o) {
    CLI::App* cmd = app.add_subcommand(
        "shell", "Interactive console over a live simulation: run, stop, inspect, branch");
    cmd->add_option("SRC", o.source, "Case file (.toml), checkpoint (.ckpt) or run directory")
        ->check(CLI::ExistingPath);
    cmd->add_option("--set", o.overrides, "Override a setting of SRC, as for nigori run")
        ->type_name("KEY=VALUE")
        ->allow_extra_args(false)
        ->take_all();
    cmd->add_option("--script", o.script,
                    "Run the commands of FILE (no terminal); stop at the first error")
        ->type_name("FILE")
        ->check(CLI::ExistingFile);
    cmd->add_option("--threads", o.threads,
                    "Number of OpenMP threads (at most four per core); 0: OMP_NUM_THREADS or all "
                    "cores (default). Fewer while other processes keep the cores busy (checked "
                    "four times a second); the results do not depend on the count")
        ->type_name("N")
        ->check(nigori::ThreadCountCheck());
    cmd->add_option("--history", o.history,
                    "History file of interactive sessions (default ~/.nigori_history; '' for none)")
        ->type_name("FILE");
    cmd->footer(std::string(ShellIntro) + shell::FullHelp() + ShellExamples);
    return cmd;
}

int RunShellCommand(shell::ConsoleOptions o) {
    if (o.history == "default") {
        const char* home = std::getenv("HOME");
        o.history = home != nullptr ? std::string(home) + "/.nigori_history" : "";
    }
    return shell::RunConsole(o);
}

}  // namespace nigori::cli

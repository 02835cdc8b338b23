#pragma once
/// The front end of `nigori shell`: where the command lines of a Session come from.
///   a terminal    GNU readline: line editing, history (kept in a file), tab completion of
///                 commands, case keys and field names; Ctrl-C abandons the line being typed
///                 or stops a run; an error is printed and the session goes on
///   piped stdin   one command per line, no prompt; an error is printed and the session goes
///                 on; the exit status is 1 if any command failed (as sqlite3)
///   --script FILE the file's lines; the first error ends it with status 1, naming FILE:LINE
/// SIGINT only sets a flag (the one global of the shell), polled between steps.
#include <string>
#include <vector>

namespace nigori::shell {

struct ConsoleOptions {
    std::string source;                  ///< loaded first (load SRC) unless empty
    std::vector<std::string> overrides;  ///< KEY=VALUE for that load
    std::string script;                  ///< run this file instead of reading stdin
    int threads = 0;                     ///< OpenMP threads; 0 keeps the default
    std::string history;                 ///< history file of interactive sessions; "" none
};

/// Runs the session; returns the process exit status (0 done; 1 an error in a script, a
/// failed command on piped input, or a failed initial load; 130 a script interrupted).
int RunConsole(const ConsoleOptions& options);

/// Completion candidates for the word being typed: commands at the start of the line, then
/// by command: case keys (get, set, branch KEY=), field names (stats, probe, render
/// --field), command names (help). before is the line up to the word. Empty when files are
/// the candidates (load, save, render FILE, checkpoint) or nothing fits.
std::vector<std::string> CompletionCandidates(const std::string& before, const std::string& word);

}  // namespace nigori::shell

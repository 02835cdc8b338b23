#include "shell/console.h"

#include <errno.h>
#include <fmt/format.h>
#include <readline/history.h>
#include <readline/readline.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>

#include "case/case_loader.h"
#include "render/field_values.h"
#include "shell/session.h"

namespace nigori::shell {

namespace {

/// Set by SIGINT, cleared by whoever handles it: the one global of the shell (a signal
/// handler can reach nothing else).
std::atomic<bool> interruptFlag{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void ShellOnInterrupt(int) { interruptFlag = true; }

/// Installs the SIGINT handler without SA_RESTART, so that a blocking read returns EINTR
/// (readline's wait for a key, the read of a piped line) and the flag is seen at once.
class InterruptHandler {
  public:
    InterruptHandler() {
        struct sigaction sa {};
        sa.sa_handler = ShellOnInterrupt;
        sigemptyset(&sa.sa_mask);
        sa.sa_flags = 0;
        sigaction(SIGINT, &sa, &previous);
    }
    ~InterruptHandler() { sigaction(SIGINT, &previous, nullptr); }
    InterruptHandler(const InterruptHandler&) = delete;
    InterruptHandler& operator=(const InterruptHandler&) = delete;

  private:
    struct sigaction previous {};
};

/// Key code the readline input function returns when Ctrl-C arrives while a line is typed.
constexpr int InterruptKey = 3;

/// readline's input function: its default, except that SIGINT gives InterruptKey.
extern "C" int ShellReadKey(FILE* stream) {
    for (;;) {
        unsigned char ch = 0;
        const ssize_t n = read(fileno(stream), &ch, 1);
        if (n == 1) return ch;
        if (n == 0) return EOF;
        if (errno != EINTR) return EOF;
        if (interruptFlag) return InterruptKey;
    }
}

/// Bound to InterruptKey: abandon the line being typed (readline returns "").
extern "C" int ShellAbandonLine(int, int) {
    rl_point = rl_end;
    rl_redisplay();
    std::fputs("^C\n", rl_outstream);
    std::fflush(rl_outstream);
    rl_replace_line("", 0);
    rl_point = rl_end = 0;
    rl_done = 1;
    return 0;
}

/// readline's completion: candidates from CompletionCandidates, else file names.
extern "C" char** ShellComplete(const char* text, int start, int) {
    const std::string before(rl_line_buffer, static_cast<std::size_t>(start));
    const std::vector<std::string> found = CompletionCandidates(before, text);
    if (found.empty()) return nullptr;  // readline falls back to file names
    rl_attempted_completion_over = 1;
    // matches[0] is what replaces text: the common prefix of all candidates.
    std::string common = found.front();
    for (const std::string& f : found) {
        std::size_t k = 0;
        while (k < common.size() && k < f.size() && common[k] == f[k]) ++k;
        common.resize(k);
    }
    char** matches = static_cast<char**>(std::malloc((found.size() + 2) * sizeof(char*)));
    matches[0] = strdup(common.c_str());
    for (std::size_t k = 0; k < found.size(); ++k) matches[k + 1] = strdup(found[k].c_str());
    matches[found.size() + 1] = nullptr;
    // No space after a table prefix ("time.", "probe[") or a KEY= .
    const char last = common.empty() ? ' ' : common.back();
    rl_completion_suppress_append =
        found.size() == 1 && (last == '.' || last == '[' || last == '=');
    return matches;
}

/// Reads one line from fd (without the newline); nullopt at the end of input. An interrupt
/// while waiting is ignored (cleared).
std::optional<std::string> ReadPipedLine(int fd, std::string& buffer) {
    for (;;) {
        const std::size_t nl = buffer.find('\n');
        if (nl != std::string::npos) {
            std::string line = buffer.substr(0, nl);
            buffer.erase(0, nl + 1);
            return line;
        }
        char chunk[4096];
        const ssize_t n = read(fd, chunk, sizeof chunk);
        if (n > 0) {
            buffer.append(chunk, static_cast<std::size_t>(n));
        } else if (n == 0) {
            if (buffer.empty()) return std::nullopt;
            std::string line;
            line.swap(buffer);
            return line;
        } else if (errno == EINTR) {
            interruptFlag = false;
        } else {
            return std::nullopt;
        }
    }
}

bool StartsWith(const std::string& s, const std::string& prefix) { return s.rfind(prefix, 0) == 0; }

/// The key paths a word may complete to: plain keys, "table[" for [[...]] blocks, and the
/// keys of a block once its index is typed ("probe[1]." or "probe.1.").
std::vector<std::string> KeyCandidates(const std::string& word) {
    std::vector<std::string> out;
    std::vector<std::string> blocks;
    for (const KeyDoc& d : CaseKeys()) {
        const std::size_t bracket = d.path.find("[]");
        if (bracket == std::string::npos) {
            out.push_back(d.path);
            continue;
        }
        const std::string table = d.path.substr(0, bracket);
        const std::string key = d.path.substr(bracket + 3);
        if (std::find(blocks.begin(), blocks.end(), table) == blocks.end()) {
            blocks.push_back(table);
            out.push_back(table + "[");
        }
        // "probe[12]." or "probe.12." typed: the keys of that block.
        for (const char* open : {"[", "."}) {
            const std::string head = table + open;
            if (!StartsWith(word, head)) continue;
            std::size_t k = head.size();
            while (k < word.size() && word[k] >= '0' && word[k] <= '9') ++k;
            const std::string close = *open == '[' ? "]." : ".";
            if (k > head.size() && word.compare(k, close.size(), close) == 0)
                out.push_back(word.substr(0, k + close.size()) + key);
        }
    }
    return out;
}

}  // namespace

std::vector<std::string> CompletionCandidates(const std::string& before, const std::string& word) {
    const std::vector<std::string> words = SplitWords(before);
    std::vector<std::string> pool;
    if (words.empty()) {
        for (const CommandInfo& c : Commands()) pool.push_back(c.name);
        pool.push_back("exit");
    } else {
        const std::string& cmd = words.front();
        std::string kind;
        for (const CommandInfo& c : Commands())
            if (c.name == cmd) kind = c.complete;
        if (cmd == "render" && !words.empty() && words.back() == "--field") kind = "field";
        if (cmd == "render" && words.size() >= 2 && words.back() != "--field" &&
            StartsWith(word, "--")) {
            pool = {"--field",    "--size",  "--view",          "--range",
                    "--colormap", "--style", "--deposit-scale", "--spacing"};
        } else if (kind == "key" && !(cmd == "branch" && words.size() == 1)) {
            for (const std::string& k : KeyCandidates(word))
                pool.push_back(cmd == "get" || (cmd == "set" && words.size() == 1) ||
                                       k.back() == '.' || k.back() == '['
                                   ? k
                                   : k + "=");
        } else if (kind == "field" && (cmd != "probe" || words.size() >= 3)) {
            pool = render::DrawableFields();
            pool.insert(pool.begin(), "position");
        } else if (kind == "command") {
            for (const CommandInfo& c : Commands()) pool.push_back(c.name);
        }
    }
    std::vector<std::string> out;
    for (const std::string& p : pool)
        if (StartsWith(p, word)) out.push_back(p);
    return out;
}

int RunConsole(const ConsoleOptions& o) {
    InterruptHandler handler;
    const bool script = !o.script.empty();
    const bool terminal = !script && isatty(STDIN_FILENO) == 1 && isatty(STDOUT_FILENO) == 1;
    SessionOptions so;
    so.threads = o.threads;
    so.progress = isatty(STDOUT_FILENO) == 1;
    so.interrupted = [] { return interruptFlag.load(); };
    Session session(so);

    const auto fail = [](const std::string& where, const std::string& message) {
        std::fflush(stdout);
        fmt::print(stderr, "error: {}{}\n", where, message);
        std::fflush(stderr);
    };
    // Runs one line; false when the session should end. failed is set on an error.
    bool failed = false;
    const auto execute = [&](const std::string& line, const std::string& where) {
        interruptFlag = false;
        try {
            return session.Execute(line);
        } catch (const CommandError& e) {
            fail(where, e.what());
            failed = true;
            return true;
        }
    };

    if (!o.source.empty()) {
        std::string line = "load '" + o.source + "'";
        for (const std::string& ov : o.overrides) line += " '" + ov + "'";
        execute(line, "");
        if (failed) return 1;
    }

    if (script) {
        std::ifstream in(o.script);
        if (!in) {
            fail("", fmt::format("cannot open the script {}", o.script));
            return 1;
        }
        int number = 0;
        for (std::string line; std::getline(in, line);) {
            ++number;
            if (!execute(line, fmt::format("{}:{}: ", o.script, number))) return 0;
            if (failed) return 1;
            if (session.LastRunInterrupted()) {
                fail(fmt::format("{}:{}: ", o.script, number), "interrupted; the script stops");
                return 130;
            }
        }
        return 0;
    }

    if (!terminal) {
        std::string buffer;
        while (const auto line = ReadPipedLine(STDIN_FILENO, buffer)) {
            if (!execute(*line, "")) break;
        }
        return failed ? 1 : 0;
    }

    rl_readline_name = "nigori";
    rl_catch_signals = 0;
    rl_getc_function = ShellReadKey;
    rl_attempted_completion_function = ShellComplete;
    rl_bind_key(InterruptKey, ShellAbandonLine);
    // append_history needs the file to exist: a missing one is created empty.
    if (!o.history.empty() && read_history(o.history.c_str()) != 0)
        write_history(o.history.c_str());
    fmt::print(
        "nigori shell: help lists the commands; Tab completes; Ctrl-C stops a run; quit "
        "or Ctrl-D ends.\n");
    for (;;) {
        const std::string branch = session.CurrentBranch();
        const std::string prompt = branch.empty() ? "nigori> " : "nigori " + branch + "> ";
        interruptFlag = false;
        char* raw = readline(prompt.c_str());
        if (raw == nullptr) {  // Ctrl-D
            fmt::print("\n");
            break;
        }
        const std::string line = raw;
        std::free(raw);
        if (interruptFlag) {  // Ctrl-C while typing: the line was abandoned
            interruptFlag = false;
            continue;
        }
        if (line.find_first_not_of(" \t") != std::string::npos) {
            add_history(line.c_str());
            if (!o.history.empty()) append_history(1, o.history.c_str());
        }
        if (!execute(line, "")) break;
    }
    if (!o.history.empty()) history_truncate_file(o.history.c_str(), 1000);
    return 0;
}

}  // namespace nigori::shell

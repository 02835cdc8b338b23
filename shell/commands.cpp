// The command table of nigori shell: usage and help text, and the line splitter.
#include <fmt/format.h>

#include "shell/session.h"

namespace nigori::shell {

const std::vector<CommandInfo>& Commands() {
    static const std::vector<CommandInfo> commands = {
        {"load", "load SRC [KEY=VALUE...]",
         "Replace the current branch with a case, a checkpoint or a run directory",
         "SRC is a case file (.toml: the initial state at t = 0), a checkpoint (.ckpt) or the\n"
         "run directory of nigori run (its newest valid checkpoint). KEY=VALUE overrides a\n"
         "setting as --set does; from a checkpoint, settings that describe the particle set\n"
         "are refused. Other branches and checkpoints of the session are kept.",
         "file"},
        {"run", "run DURATION | run until TIME | run",
         "Advance the current branch by DURATION seconds, to TIME, or to time.end",
         "Steps land on every output time of the case (output.field_every, diagnostics_every,\n"
         "frame_every) and on the end time, as in nigori run, so a run to an output time\n"
         "continues exactly like one long run. Ctrl-C stops after the current step and keeps\n"
         "the session (the state is that after the last step). On a terminal a progress bar\n"
         "is shown.",
         ""},
        {"step", "step [N]", "Take N time steps (default 1)",
         "Steps are capped at the output times as in run.", ""},
        {"status", "status", "Time, step, dt, particle counts, PPE iterations, sediment and front",
         "Also the state hash (as nigori inspect prints it for a checkpoint) and the settings\n"
         "changed since the branch began.",
         ""},
        {"get", "get [KEY|TABLE]", "Show settings of the current branch",
         "KEY as in --set (time.cfl, probe.0.position or probe[0].position); a table (time,\n"
         "sediment, probe[1]) shows all its keys; no argument shows every setting.",
         "key"},
        {"set", "set KEY VALUE | set KEY=VALUE...",
         "Change settings of the current branch, with the checks of --set",
         "VALUE is TOML (strings may go without quotes: set sediment.model model_1). Settings\n"
         "that describe the particle set (particles.*, domain.*, [[fluid]], [[wall]]) are\n"
         "refused: load the case again for those. The change applies from the next step.",
         "key"},
        {"probe", "probe X Y [FIELD...]",
         "Field values at the point (X, Y) in metres (SPH interpolation)",
         "Shepard average over the particles within the kernel support (fluid particles, or\n"
         "wall particles for fields that live on walls such as deposit). Default fields:\n"
         "velocity, pressure and, with sediment, concentration.",
         "field"},
        {"stats", "stats FIELD",
         "Count, minimum, maximum, mean and where the extremes are, for one field",
         "Over the fluid particles, or the wall particles for fields that live on walls\n"
         "(deposit, shields). Vector fields by their magnitude.",
         "field"},
        {"render", "render FILE.png [--field F] [--view X0,X1,Y0,Y1] [OPTIONS]",
         "Draw the current state into a PNG (headless)",
         "Options as in nigori render: --field F, --size WxH, --view X0,X1,Y0,Y1, --range LO,HI,\n"
         "--colormap NAME, --style discs|interpolated|auto, --deposit-scale E, --spacing D0.",
         "file"},
        {"checkpoint", "checkpoint [NAME]",
         "Keep the current state in memory under NAME (default BRANCH-STEP)",
         "A NAME ending in .ckpt is also written to that file (nigori inspect, branch, render\n"
         "and load read it). Go back with restore NAME, or start a branch there with\n"
         "branch NEW --from NAME.",
         "file"},
        {"checkpoints", "checkpoints", "List the checkpoints kept in memory", "", ""},
        {"restore", "restore NAME",
         "Set the current branch back to a checkpoint (its state and settings)", "", "branch"},
        {"branch", "branch NAME [KEY=VALUE...] [--from CHECKPOINT]",
         "Start a new branch from the current state (or a checkpoint) with changed settings",
         "The new branch is a copy made by checkpoint and restore, as nigori branch makes one;\n"
         "the same settings are refused. It does not become current: switch NAME.",
         "key"},
        {"branches", "branches", "List the branches (* marks the current one)", "", ""},
        {"switch", "switch NAME", "Make branch NAME the current one", "", "branch"},
        {"diff", "diff A B", "How two branches differ now: settings, time, front, sediment, fields",
         "Fields are compared particle by particle (matched by id): the largest difference of\n"
         "each, and where it is.",
         "branch"},
        {"save", "save DIR",
         "Write the current branch as a run directory (DIR must not exist or be empty)",
         "DIR gets case.resolved.toml, lineage.toml, run.log (what the session did on this\n"
         "branch), diagnostics.csv (rows at the output times since the branch began),\n"
         "fields/ (one snapshot of the current state), deposit.csv with sediment, and\n"
         "checkpoints/checkpoint_<step>.ckpt, so nigori resume, render and inspect work on it.",
         "file"},
        {"help", "help [COMMAND]", "List the commands, or explain one", "", "command"},
        {"quit", "quit", "End the session (also exit, or Ctrl-D)", "", ""},
    };
    return commands;
}

std::string HelpText(const std::string& command) {
    if (command.empty()) {
        std::string out = "Commands (help COMMAND for more):\n";
        for (const CommandInfo& c : Commands()) {
            out += fmt::format("  {:<12} {}\n", c.name, c.summary);
        }
        return out;
    }
    for (const CommandInfo& c : Commands()) {
        if (c.name == command) {
            std::string out = fmt::format("usage: {}\n{}.\n", c.usage, c.summary);
            if (!c.details.empty()) out += c.details + "\n";
            return out;
        }
    }
    throw CommandError(
        fmt::format("help: no command '{}'; the commands are listed by help", command));
}

std::string FullHelp() {
    std::string out = "Commands:\n";
    for (const CommandInfo& c : Commands()) {
        out += fmt::format("  {}\n      {}.\n", c.usage, c.summary);
        std::string details = c.details;
        std::size_t start = 0;
        while (start < details.size()) {
            const std::size_t end = std::min(details.find('\n', start), details.size());
            out += "      " + details.substr(start, end - start) + "\n";
            start = end + 1;
        }
    }
    return out;
}

std::vector<std::string> SplitWords(const std::string& line) {
    std::vector<std::string> words;
    std::string word;
    bool inWord = false;
    char quote = 0;
    for (const char ch : line) {
        if (quote != 0) {
            if (ch == quote) {
                quote = 0;
            } else {
                word += ch;
            }
        } else if (ch == '\'' || ch == '"') {
            quote = ch;
            inWord = true;
        } else if (ch == '#' && !inWord) {
            break;
        } else if (ch == ' ' || ch == '\t' || ch == '\r' || ch == '\n') {
            if (inWord) words.push_back(word);
            word.clear();
            inWord = false;
        } else {
            word += ch;
            inWord = true;
        }
    }
    if (quote != 0) {
        throw CommandError(fmt::format("unterminated {} quote in: {}", quote, line));
    }
    if (inWord) words.push_back(word);
    return words;
}

}  // namespace nigori::shell

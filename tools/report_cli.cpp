#include "report_cli.h"

#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "case/case_loader.h"
#include "report_script.h"

namespace nigori::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* ReportFooter = R"(Writes into DIR (created):
  front.png            x_front against t_f (front.csv), one line per run, legend by settling
                       model
  suspension.png       the share of the grains in suspension against t_f, one line per run
  deposit.png          deposited mass per bed area against x at each run's last output
                       (deposit.csv)
  panels_<run>.png     concentration at the times the front passed the reference point and
                       t_f = 5, 10, 20 s (nigori render --panels), else four times of the run
  report.md            the figures, the front at t_f = 5, 10, 20 s, run-out, when the
                       fronts part, the share in suspension and when each head is lost, peak
                       deposit and where, the sediment budget against the released mass, the
                       settings that differ between the runs and each run's parent
<run> is the run directory's name, so the names must differ.

The plots are drawn by matplotlib with /usr/bin/python3 (set NIGORI_PYTHON for another
interpreter); install it with tools/install-deps --python.

Example (the McLeod study, tools/study-mcleod):
  nigori report runs/mcleod/model_1 runs/mcleod/model_2 -o runs/mcleod/report)";

}  // namespace

CLI::App* AddReportCommand(CLI::App& app, ReportArgs& args) {
    CLI::App* cmd = app.add_subcommand(
        "report", "Compare runs: front, deposit and concentration figures and report.md");
    cmd->add_option("RUN", args.runs, "Run directories (nigori run / branch -o)")
        ->required()
        ->check(CLI::ExistingDirectory);
    cmd->add_option("-o,--out", args.outDir, "Report directory (created)")
        ->type_name("DIR")
        ->required();
    cmd->footer(ReportFooter);
    return cmd;
}

int RunReportCommand(const ReportArgs& args) {
    const char* env = std::getenv("NIGORI_PYTHON");
    const std::string python = env != nullptr && *env != '\0' ? env : "/usr/bin/python3";
    if (access(python.c_str(), X_OK) != 0) {
        fmt::print(stderr,
                   "error: no Python at {} for the plots; install Debian's python3 with "
                   "tools/install-deps --python, or set NIGORI_PYTHON\n",
                   python);
        return 1;
    }
    std::error_code ec;
    fs::create_directories(args.outDir, ec);
    if (ec) {
        fmt::print(stderr, "error: cannot create '{}': {}\n", args.outDir, ec.message());
        return 1;
    }
    // The helper files in DIR (the script, the resolved settings) are removed at the end, and
    // at once when one cannot be written (a full disk).
    std::vector<fs::path> helpers;
    const auto removeHelpers = [&] {
        std::error_code ignored;
        for (const fs::path& f : helpers) fs::remove(f, ignored);
    };
    const auto writeHelper = [&](const fs::path& file, const std::string& text) {
        helpers.push_back(file);
        errno = 0;
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out << text;
        out.flush();
        if (out) out.close();
        if (out) return true;
        fmt::print(stderr, "error: cannot write '{}': {}\n", file.string(),
                   errno != 0 ? std::strerror(errno) : "I/O error");
        removeHelpers();
        return false;
    };
    const fs::path script = fs::path(args.outDir) / ".nigori_report.py";
    if (!writeHelper(script, ReportScript)) return 1;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    std::vector<std::string> argv = {python, script.string(), "-o", args.outDir};
    if (!ec) {
        argv.push_back("--nigori");
        argv.push_back(self.string());
    }
    // Each run's settings as this nigori resolves them: a key that an older run's
    // case.resolved.toml lacks has its current default, so the runs compare by what they ran
    // with, not by which keys their files happen to spell out.
    for (std::size_t k = 0; k < args.runs.size(); ++k) {
        const fs::path own = fs::path(args.runs[k]) / "case.resolved.toml";
        std::string text;
        if (fs::exists(own, ec)) {
            try {
                text = ResolvedToml(LoadCaseFile(own.string()));
            } catch (const std::exception& e) {
                fmt::print(stderr,
                           "warning: {}; its settings are compared as the file spells them "
                           "(keys it lacks show as None)\n",
                           e.what());
            }
        }
        std::string resolvedArg;
        if (!text.empty()) {
            const fs::path file =
                fs::path(args.outDir) / fmt::format(".nigori_resolved_{}.toml", k);
            if (!writeHelper(file, text)) return 1;
            resolvedArg = file.string();
        }
        argv.push_back("--resolved");
        argv.push_back(resolvedArg);
    }
    for (const std::string& r : args.runs) argv.push_back(r);
    std::vector<char*> cargv;
    for (std::string& a : argv) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    std::fflush(stdout);
    const pid_t pid = fork();
    if (pid < 0) {
        fmt::print(stderr, "error: cannot start {}\n", python);
        removeHelpers();
        return 1;
    }
    if (pid == 0) {
        execv(python.c_str(), cargv.data());
        _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    removeHelpers();
    if (WIFEXITED(status)) return WEXITSTATUS(status) == 0 ? 0 : 1;
    return 1;
}

}  // namespace nigori::cli

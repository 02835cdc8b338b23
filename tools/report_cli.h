#pragma once
/// `nigori report RUN... -o DIR`: figures and report.md comparing runs (tools/report.py).
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace nigori::cli {

struct ReportArgs {
    std::vector<std::string> runs;
    std::string outDir;
};

CLI::App* AddReportCommand(CLI::App& app, ReportArgs& args);
/// Runs the embedded tools/report.py with /usr/bin/python3 (or $NIGORI_PYTHON); returns the
/// exit code.
int RunReportCommand(const ReportArgs& args);

}  // namespace nigori::cli

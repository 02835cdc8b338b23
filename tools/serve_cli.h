#pragma once
/// The `nigori serve` subcommand: its options, help text and the server's life (serve/).
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace nigori::cli {

struct ServeArgs {
    std::string source;  ///< case, checkpoint or run directory
    std::vector<std::string> overrides;
    bool watch = false;
    bool readOnly = false;
    std::string bind = "127.0.0.1";
    int port = 8765;
    int threads = 0;
    std::string out;  ///< the session's frames and movies; "": a temporary directory
};

/// Adds `serve` with its options and help to app.
CLI::App* AddServeCommand(CLI::App& app, ServeArgs& args);

/// Serves until SIGINT or SIGTERM; returns the exit status.
int RunServeCommand(const ServeArgs& args);

}  // namespace nigori::cli

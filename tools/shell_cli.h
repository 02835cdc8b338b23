#pragma once
/// The `nigori shell` subcommand: its options, help text and the call into shell/console.h.
#include <CLI/CLI.hpp>

#include "shell/console.h"

namespace nigori::cli {

/// Adds `shell` with its options and help (every command of the shell) to app.
CLI::App* AddShellCommand(CLI::App& app, shell::ConsoleOptions& options);

/// Runs the console; returns the exit status.
int RunShellCommand(shell::ConsoleOptions options);

}  // namespace nigori::cli

#pragma once
/// The `nigori render` subcommand: its options, help text and the call into run/render_command.h.
#include <CLI/CLI.hpp>
#include <string>

#include "render/frame_renderer.h"

namespace nigori::cli {

struct RenderArgs {
    std::string source, out, field = "concentration", size, times, view, range;
    std::string colormap = "viridis", style = "auto", movie, panels;
    double every = 0, fps = 25, depositScale = 0, spacing = 0;
    bool quiet = false;
};

/// Adds the options of one frame (--field, --size, --view, --range, --colormap, --style,
/// --deposit-scale, --spacing) to cmd; nigori render and the shell's render share them.
void AddFrameOptions(CLI::App* cmd, RenderArgs& args);

/// The frame options of args. Throws std::invalid_argument naming a bad option value.
render::FrameOptions FrameOptionsOf(const RenderArgs& args);

/// Adds `render` with its options and help to app.
CLI::App* AddRenderCommand(CLI::App& app, RenderArgs& args);

/// Checks the option values and runs the command; returns the exit status.
int RunRenderCommand(const RenderArgs& args);

}  // namespace nigori::cli

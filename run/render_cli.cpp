#include "run/render_cli.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "render/colormap.h"
#include "render/field_values.h"
#include "run/number_check.h"
#include "run/render_command.h"

namespace nigori::cli {

namespace {

constexpr const char* RenderFooter = R"(SRC is one of:
  a run directory (OUT of nigori run): its fields/fields_<step>.h5, with the particle spacing
      and h/d0 read from case.resolved.toml
  a field file fields_<step>.h5, a fields directory, or its fields.xmf
  a checkpoint (.ckpt) or a checkpoints directory: the state restored from the case it
      carries (a run directory with only checkpoints works too)

What is written:
  -o DIR        DIR/frame_NNNNN.png, one per selected time, numbered from 0 in time order
  -o FILE.png   one frame (a single time), or the --panels figure
  --movie M.mp4 an H.264 MP4 (yuv420p, plays everywhere) encoded by ffmpeg from raw frames;
                sizes are rounded up to even numbers
Times: every snapshot of SRC, or the ones nearest to --times T1,T2,... or to the multiples of
--every DT (a warning says when the nearest is not close).

A frame shows the field on the fluid particles in a perceptual colour map, as particle discs or
interpolated onto the pixels with the SPH kernel (Wendland C2, Shepard-normalised; default for
concentration); walls and bed in grey; the deposited layer as a sand-coloured band on the bed,
its thickness exaggerated by the factor in the legend; a colour bar with the field's name and
unit, the simulated time and a length scale. The view is the case geometry (the particles of
the first selected time), aspect ratio kept. Colour range and exaggeration are shared by all
frames of one command. Rendering is off-screen (OSMesa): no X server or DISPLAY is needed.

Colour maps: )";

constexpr const char* RenderExamples = R"(
Examples:
  nigori render runs/dam -o runs/dam/png --field velocity
  nigori render runs/dam --field velocity --every 0.02 --movie dam.mp4 --fps 25
  nigori render runs/m2 -o fig2.png --panels 5,10,20,40 --size 1600x1800
  nigori render runs/dam/fields/fields_00001200.h5 -o zoom.png --field pressure \
      --view 0.3,0.6,0,0.15 --range 0,2000 --style discs --colormap magma

Exit status: 0 done; 1 bad option, unreadable SRC or a write error.
)";

std::string Footer() {
    std::string out = RenderFooter;
    out += fmt::format("{}.\nFields: {}.\n", fmt::join(render::Colormap::Names(), ", "),
                       fmt::join(render::DrawableFields(), ", "));
    return out + RenderExamples;
}

}  // namespace

void AddFrameOptions(CLI::App* cmd, RenderArgs& a) {
    cmd->add_option("--field", a.field,
                    "Particle field to show (vectors by magnitude); default concentration")
        ->type_name("F");
    cmd->add_option("--size", a.size,
                    "Frame size in pixels, default 1600x600 (--panels: 1600 "
                    "wide, as tall as the panels need); 16..16384 a side, at most 2^27 "
                    "pixels (16384x8192)")
        ->type_name("WxH");
    cmd->add_option("--view", a.view, "Zoom to this world rectangle (m)")->type_name("X0,X1,Y0,Y1");
    cmd->add_option("--range", a.range,
                    "Colour-bar range in the field's unit; default: the data's, rounded")
        ->type_name("LO,HI");
    cmd->add_option("--colormap", a.colormap,
                    "Colour map: viridis (default), magma, inferno, "
                    "plasma, cividis")
        ->type_name("NAME");
    cmd->add_option("--style", a.style,
                    "discs (one per particle), interpolated (smooth SPH field) or auto "
                    "(interpolated for concentration, discs otherwise)")
        ->type_name("STYLE");
    cmd->add_option("--deposit-scale", a.depositScale,
                    "Exaggeration of the deposit band's thickness; default: about 3 spacings "
                    "at its thickest, a round factor shown in the legend")
        ->type_name("E")
        ->check(PositiveFinite());
    cmd->add_option("--spacing", a.spacing,
                    "Particle spacing d0 (m); default: from the case, else from the particles")
        ->type_name("D0")
        ->check(PositiveFinite());
}

render::FrameOptions FrameOptionsOf(const RenderArgs& a) {
    render::FrameOptions f;
    f.field = a.field;
    f.colormap = a.colormap;
    f.style = render::ParseFrameStyle(a.style);
    if (!a.size.empty()) ParseSize(a.size, f.width, f.height);
    if (!a.view.empty()) f.view = ParseView(a.view);
    if (!a.range.empty()) f.range = ParseRange(a.range);
    f.depositScale = a.depositScale;
    f.spacing = a.spacing;
    return f;
}

CLI::App* AddRenderCommand(CLI::App& app, RenderArgs& a) {
    CLI::App* cmd = app.add_subcommand(
        "render", "Draw PNG frames, a movie or a multi-panel figure of a run's fields (headless)");
    cmd->add_option("SRC", a.source, "Run directory, field file (.h5) or checkpoint")
        ->required()
        ->check(CLI::ExistingPath);
    cmd->add_option("-o,--out", a.out,
                    "Directory for frame_NNNNN.png (frames of an earlier, longer render there "
                    "are removed), or one .png file (one time, or --panels)")
        ->type_name("DEST");
    AddFrameOptions(cmd, a);
    cmd->add_option("--times", a.times, "Only the snapshots nearest to these times (s)")
        ->type_name("T1,T2,...");
    cmd->add_option("--every", a.every, "Only the snapshots nearest to multiples of DT (s)")
        ->type_name("DT")
        ->check(PositiveFinite());
    cmd->add_option("--movie", a.movie, "Also encode the frames into this H.264 MP4 (ffmpeg)")
        ->type_name("FILE.mp4");
    cmd->add_option("--fps", a.fps, "Movie frames per second (default 25)")
        ->type_name("N")
        ->check(PositiveFinite());
    cmd->add_option("--panels", a.panels,
                    "One figure (-o) of these times stacked, with one shared colour bar")
        ->type_name("T1,T2,...");
    cmd->add_flag("-q,--quiet", a.quiet, "Print only warnings and errors");
    cmd->footer(Footer());
    return cmd;
}

int RunRenderCommand(const RenderArgs& a) {
    RenderCommandOptions o;
    try {
        o.source = a.source;
        o.out = a.out;
        o.frame = FrameOptionsOf(a);
        o.sizeGiven = !a.size.empty();
        if (!a.times.empty())
            o.times = ParseNumberList(a.times, "--times", 0, "times in seconds, e.g. 0.5,1,2");
        if (!a.panels.empty())
            o.panels = ParseNumberList(a.panels, "--panels", 0, "times in seconds, e.g. 5,10,20");
        o.every = a.every;
        o.movie = a.movie;
        o.fps = a.fps;
        o.quiet = a.quiet;
    } catch (const std::invalid_argument& e) {
        fmt::print(stderr, "error: {}\n", e.what());
        return 1;
    }
    return RenderCommand(o);
}

}  // namespace nigori::cli

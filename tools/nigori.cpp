// nigori: command-line front end of the 2-D incompressible SPH water simulator.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <string>
#include <variant>
#include <vector>

#include "case/case_loader.h"
#include "core/particles.h"
#include "io/run.h"
#include "render_cli.h"
#include "tune_malloc.h"

#ifndef NIGORI_VERSION
#define NIGORI_VERSION "unknown"
#endif

namespace {

constexpr const char* RunFooterStart =
    R"(OUT is -o if given, else output.dir of the case; one of them is required.

OUT contains:
  case.resolved.toml   every setting of the run, defaults filled in (a valid case file)
  run.log              the full log: setup, warnings, progress, timing summary
  diagnostics.csv      one row at t = 0, every output.diagnostics_every seconds and at the
                       end: time, step, dt, n_fluid, ppe_iterations, ppe_residual,
                       max_density_error, kinetic_energy, fluid_volume, then one column per
                       probe
  fields/fields.xmf    XDMF time series of the field files; open it in ParaView
  fields/fields_<step>.h5
                       HDF5 snapshot at t = 0, every output.field_every seconds and at the
                       end: one dataset per particle field (listed below), the int32
                       connectivity 0..N-1, and root attributes time (s) and step
  frames/frame_NNNNN.png
                       PNG frames of output.frame_field when output.frame_every > 0, at
                       t = NNNNN * frame_every (redraw them with nigori render)
Field files of an earlier run in OUT/fields are removed; other files in OUT are overwritten.
)";

constexpr const char* RunFooterEnd =
    R"(Exit status: 0 done; 1 invalid case, usage or I/O error; 2 the simulation stopped
(non-finite values or time step below time.min_dt; the last state is written);
130 interrupted (Ctrl-C; the current state is written).

Examples:
  nigori run dam.toml -o runs/dam
  nigori run dam.toml -o runs/fine --set particles.spacing=0.005 --set time.end=2
  nigori run dam.toml -o runs/quick --until 0.1 --threads 2 --quiet)";

/// The datasets of a field file, from the particle field registry (so the help cannot go stale).
std::string FieldListHelp() {
    nigori::ParticleArrays p;
    std::string out = "Particle fields in fields_<step>.h5 (dataset, type and shape, unit):\n";
    for (const nigori::FieldInfo& f : p.Fields()) {
        const bool vector = std::holds_alternative<std::vector<nigori::Vec2>*>(f.data);
        const bool real = std::holds_alternative<std::vector<nigori::Real>*>(f.data);
        out += fmt::format("  {:<20} {:<15} {}\n", f.name,
                           vector ? "float64 N x 2" : (real ? "float64 N" : "int32 N"),
                           f.unit == "1" ? "-" : f.unit);
    }
    out += "type: 0 fluid, 1 wall, 2 dummy, 3 retired (left the domain; hide with a Threshold).\n";
    return out;
}

struct RunArgs {
    std::string casePath;
    std::string outDir;
    std::vector<std::string> overrides;
    double until = -1;
    int threads = 0;
    bool quiet = false;
};

int Run(const RunArgs& args) {
    nigori::Case c;
    try {
        c = nigori::LoadCaseFile(args.casePath, args.overrides);
    } catch (const std::exception& e) {  // CaseError, or a failure to read the file
        fmt::print(stderr, "error: {}\n", e.what());
        return 1;
    }
    nigori::RunOptions opt;
    opt.outDir = args.outDir.empty() ? c.output.dir : args.outDir;
    if (opt.outDir.empty()) {
        fmt::print(stderr, "error: no output directory: pass -o OUT, or set output.dir in {}\n",
                   args.casePath);
        return 1;
    }
    opt.until = args.until;
    opt.threads = args.threads;
    opt.quiet = args.quiet;
    return nigori::RunCase(c, opt);
}

}  // namespace

int main(int argc, char** argv) {
    nigori::TuneMalloc();
    CLI::App app{
        "nigori " NIGORI_VERSION
        ": a 2-D incompressible SPH (ISPH) water simulator.\n"
        "Cases are TOML files; results are HDF5/XDMF fields for ParaView and a diagnostics CSV.",
        "nigori"};
    app.set_version_flag("--version", std::string("nigori ") + NIGORI_VERSION);
    app.require_subcommand(1);
    app.footer("Run 'nigori SUBCOMMAND --help' for the options of a subcommand.");

    RunArgs args;
    CLI::App* run = app.add_subcommand("run", "Simulate a case and write its results to OUT");
    run->add_option("CASE", args.casePath, "Case file (TOML)")
        ->required()
        ->check(CLI::ExistingFile);
    run->add_option("-o,--out", args.outDir,
                    "Output directory (created); default: output.dir of the case, relative to "
                    "the current directory")
        ->type_name("OUT");
    run->add_option("--set", args.overrides,
                    "Override a case key before validation, e.g. --set time.end=2 "
                    "(repeatable)")
        ->type_name("KEY=VALUE")
        ->allow_extra_args(false)
        ->take_all();
    run->add_option("--until", args.until,
                    "Stop at this simulated time instead of time.end of the case")
        ->type_name("T")
        ->check(CLI::NonNegativeNumber);
    run->add_option("--threads", args.threads,
                    "Number of OpenMP threads; 0: OMP_NUM_THREADS or all cores (default)")
        ->type_name("N")
        ->check(CLI::NonNegativeNumber);
    run->add_flag("-q,--quiet", args.quiet, "Print only warnings and errors (no progress)");
    run->footer(std::string(RunFooterStart) + "\n" + FieldListHelp() + "\n" + RunFooterEnd);

    nigori::cli::RenderArgs renderArgs;
    CLI::App* render = nigori::cli::AddRenderCommand(app, renderArgs);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : 1;
    }
    if (run->parsed()) return Run(args);
    if (render->parsed()) return nigori::cli::RunRenderCommand(renderArgs);
    return 1;
}

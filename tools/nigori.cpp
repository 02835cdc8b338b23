// nigori: command-line front end of the 2-D incompressible SPH water simulator.
#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <variant>
#include <vector>

#include "case/case_loader.h"
#include "core/particles.h"
#include "io/front_writer.h"
#include "io/inspect.h"
#include "io/lineage.h"
#include "replay/checkpoint.h"
#include "report_cli.h"
#include "run/lineage_tree.h"
#include "run/number_check.h"
#include "run/render_cli.h"
#include "run/run.h"
#include "run/start.h"
#include "run/threads.h"
#include "serve_cli.h"
#include "shell_cli.h"
#include "tune_malloc.h"

#ifndef NIGORI_VERSION
#define NIGORI_VERSION "unknown"
#endif

namespace {

/// --until T: a finite simulated time >= 0 in seconds. (CLI::NonNegativeNumber lets NaN
/// through, and a NaN stop time would silently mean time.end.)
const CLI::Validator StopTime =
    nigori::NumberCheck([](double t) { return std::isfinite(t) && t >= 0; },
                        "a finite time >= 0 in seconds", "NONNEGATIVE");

constexpr const char* RunFooterStart =
    R"(OUT is -o if given, else output.dir of the case; one of them is required.

OUT contains:
  case.resolved.toml   every setting of the run, defaults filled in (a valid case file)
  run.log              the full log: setup, warnings, progress, timing summary
  diagnostics.csv      one row at t = 0, every output.diagnostics_every seconds and at the
                       end: time, step, dt, n_fluid, ppe_iterations, ppe_residual,
                       max_density_error, kinetic_energy, fluid_volume, suspended_volume,
                       deposited_volume, sediment_mass_error, sediment_mass (kg/m: suspended
                       + deposited + carried out), sediment_mass_initial, with grain-size
                       classes suspended_volume_<class> and deposited_volume_<class>, with
                       inlets or outlets inflow_volume, outflow_volume, volume_error (m^2/m)
                       and sediment_inflow (m^3/m), then one column per probe
  energy.csv           the energy budget (J/m) at the diagnostics times: time,
                       potential_energy, kinetic_energy, then cumulative since budget_start
                       and positive where they take energy out of the flow:
                       viscous_dissipation, ds_work, shifting_work, other_work (wall guard,
                       retired particles), pressure_work, sediment_work; budget_error (PE
                       released - KE gained - viscous, ds, shifting, other, sediment),
                       gravity_work, budget_start (s), buoyant_potential_energy
                       (-sum (rho - rho0) V g.x), buoyant_released (since budget_start),
                       ds_work_buoyant, shifting_work_buoyant, other_work_buoyant,
                       sediment_work_buoyant (the same stages' work on KE + buoyant PE) and
                       buoyant_budget_error (the Boussinesq budget of a density current),
                       projection_work_buoyant (the pressure correction's share of it,
                       measured on its own) and buoyant_time_error (what is left: the
                       time error of the move)
  front.csv            with a current_front probe, at the diagnostics times: time, t_f (time
                       since the front reached diagnostics.front_reference_x; empty before),
                       x_front (m)
  deposit.csv          with sediment, at the field times: time, x, y, mass_per_area (kg/m^2)
                       per bed wall particle, or per diagnostics.deposit_bin_width bin of x
  fields/fields.xmf    XDMF time series of the field files; open it in ParaView
  fields/fields_<step>.h5
                       HDF5 snapshot at t = 0, every output.field_every seconds and at the
                       end: one dataset per particle field (listed below), the int32
                       connectivity 0..N-1, and root attributes time (s) and step
  checkpoints/checkpoint_<step>.ckpt
                       the full state (nigori inspect shows one): after the step that reaches
                       every output.checkpoint_every seconds (default 0.5; also every
                       output.checkpoint_wall_minutes of wall time if set), at the end, and
                       on Ctrl-C or SIGTERM; the newest output.checkpoint_keep are kept
                       (0, the default: all). Continue a stopped run with nigori resume OUT,
                       start a variant from any of them with nigori branch
  lineage.toml         where the run came from (nigori lineage OUT shows the tree)
  frames/frame_NNNNN.png
                       PNG frames of output.frame_field when output.frame_every > 0, at
                       t = NNNNN * frame_every (redraw them with nigori render)
  .lock                the process writing OUT (pid, host, start); empty when none. A second
                       run, resume or branch on OUT while one is running is refused
An OUT that holds an earlier run is refused unless --overwrite is given; then the earlier
run's field files and checkpoints are removed once the new run has written its first
checkpoint, and its other files are overwritten.
)";

constexpr const char* RunFooterEnd =
    R"(Exit status: 0 done; 1 invalid case, usage or I/O error; 2 the simulation stopped
(non-finite values or time step below time.min_dt; a last field file is written, no
checkpoint); 130 interrupted (Ctrl-C or SIGTERM: fields and a checkpoint of the current
state are written, and the message gives the nigori resume command).

Examples:
  nigori run dam.toml -o runs/dam
  nigori run dam.toml -o runs/fine --set particles.spacing=0.005 --set time.end=2
  nigori run dam.toml -o runs/quick --until 0.1 --threads 2 --quiet)";

constexpr const char* ResumeFooter =
    R"HELP(Continues the run in OUT from the newest valid checkpoint in OUT/checkpoints, with the
settings stored in it, exactly as if the run had never stopped (same steps, same state hash,
with any thread count). A damaged newest checkpoint is reported by name and the one before it
is used; damaged files are renamed to *.damaged. A checkpoint whose case is not OUT's
(another name, or other geometry/spacing than OUT/case.resolved.toml) is refused.

What happens in OUT:
  diagnostics.csv      rows up to the checkpoint's time are kept, the run appends to them
  energy.csv           likewise; the budget goes on from the checkpoint's counters
  fields/              snapshots after the checkpoint's step are removed and written again
  checkpoints/         the run goes on writing checkpoints there
  run.log              appended to
  lineage.toml         gets a [[resume]] entry

Without --until a resume goes to where the run was going: the --until it was started (or last
resumed) with, kept in lineage.toml, else time.end. A run stopped by --until T ends with a step
landing on T; resuming from that last checkpoint
reproduces a longer uninterrupted run exactly when T is a field or diagnostics output time.

Exit status: 0 done; 1 no valid checkpoint, a checkpoint of another case, or an I/O error
(nothing is changed); 2 the simulation stopped; 130 interrupted again (a new checkpoint is
written).

Examples:
  nigori resume runs/dam
  nigori resume runs/dam --until 4 --threads 2)HELP";

constexpr const char* BranchFooter =
    R"HELP(Starts a new run in OUT2 from the state in CKPT, with the checkpoint's settings changed
by --set. Physics and output settings can change (time.*, scheme.*, pressure.*, water.*,
physics.*, output.*, probes, the sediment and turbulence models, ...). Settings that describe
the state cannot: particles.*, domain.*, the shapes and initial values of [[fluid]], [[wall]]
and [[inlet]] (wall[].slip may change), [slope_tank], sediment.rho_s and the grain-size
classes (cases/README.md, "Settings that describe the state", lists every one); such a --set
is refused with a message naming the key, and OUT2 is not created. With no --set the branch
continues exactly as the parent run did.

OUT2 must not exist or be empty. It is laid out like the OUT of nigori run (see nigori run
--help): case.resolved.toml (the changed settings), run.log, diagnostics.csv and fields/ from
the checkpoint's time on, checkpoints/, and lineage.toml, which records the parent: the
checkpoint's path, its state hash and file checksum, its time and step, and every changed key
with its old and new value (nigori lineage OUT OUT2 draws the tree).

Exit status: 0 done; 1 unreadable or damaged checkpoint, invalid or refused --set, OUT2 not
empty, or an I/O error (OUT2 is not created); 2 the simulation stopped; 130 interrupted
(continue with nigori resume OUT2).

Examples:
  nigori branch runs/dam/checkpoints/checkpoint_0000001200.ckpt -o runs/dam_cfl05 \
      --set time.cfl=0.05
  nigori branch runs/dam/checkpoints/checkpoint_0000001200.ckpt -o runs/dam_m1 \
      --set sediment.model=model_1 --until 3)HELP";

constexpr const char* InspectFooter =
    R"HELP(Prints what a checkpoint holds: format version and the nigori that wrote it, simulated time
and step, particle counts by type, the state hash, whether the checksum holds, the parent
checkpoint if the run was branched (with the changed settings), the counters, the stored
fields and the settings (the resolved case). A damaged file is still inspected: what its
header says and why it cannot be used.

--json prints one JSON object with the keys format_version, time, step, n_particles,
state_hash (16 hex digits), checksum_ok, parent (null, or checkpoint, state_hash, file_hash,
time, step, changed[] of key/from/to), and also file, valid, problem, writer, real_bytes,
endianness, file_bytes, checksum, case, particles, counters, fields, settings. Values a
damaged file does not give are null.

Exit status: 0 a valid checkpoint; 1 damaged, unreadable or not for this build (the report
says why).

Examples:
  nigori inspect runs/dam/checkpoints/checkpoint_0000001200.ckpt
  nigori inspect runs/dam/checkpoints/checkpoint_0000001200.ckpt --json | jq .state_hash)HELP";

constexpr const char* LineageFooter =
    R"HELP(Draws the family tree of the given run directories from their lineage.toml files: one line
per run (case, checkpoints and their times, how often it was resumed), its branches below it
with the branch point (time, step, checkpoint, state hash) and the changed settings. Parent
runs found on disk through the lineage files are shown even if not listed; a parent that is
gone is shown as "(not found)". Runs cannot know their children: list every run to see.

Exit status: 0 done; 1 a directory without lineage.toml, or an unreadable one.

Examples:
  nigori lineage runs/dam runs/dam_m1 runs/dam_m2
  nigori lineage runs/*)HELP";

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
    out +=
        "type: 0 fluid, 1 wall, 2 dummy, 3 retired (left the domain; hide with a Threshold), "
        "4 inflow (an inlet's buffer).\n";
    return out;
}

struct RunArgs {
    std::string casePath;
    std::string outDir;
    std::vector<std::string> overrides;
    double until = -1;
    int threads = 0;
    bool quiet = false;
    bool stopAtFront = false;
    bool overwrite = false;
    double maxMemory = 0;  ///< B; 0: no limit of its own
    std::int64_t maxSteps = -1;
};

int Run(const RunArgs& args) {
    nigori::Case c;
    try {
        c = nigori::LoadCaseFile(args.casePath, args.overrides);
    } catch (const std::exception& e) {  // CaseError, or a failure to read the file
        fmt::print(stderr, "error: {}\n", nigori::ErrorText(e));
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
    opt.stopAtFront = args.stopAtFront;
    opt.overwrite = args.overwrite;
    opt.maxMemory = args.maxMemory;
    opt.maxSteps = args.maxSteps;
    if (opt.stopAtFront && nigori::FrontWriter::ProbeIndex(c.sim) < 0) {
        fmt::print(stderr,
                   "error: --stop-at-front needs a [[probe]] of kind = \"current_front\" in {}\n",
                   args.casePath);
        return 1;
    }
    return nigori::RunCase(c, opt);
}

struct ResumeArgs {
    std::string outDir;
    double until = -1;
    int threads = 0;
    double maxMemory = 0;
    bool quiet = false;
    bool stopAtFront = false;
    std::int64_t maxSteps = -1;
};

struct BranchArgs {
    std::string checkpoint;
    std::string outDir;
    std::vector<std::string> overrides;
    double until = -1;
    int threads = 0;
    double maxMemory = 0;
    bool quiet = false;
    std::int64_t maxSteps = -1;
};

int Inspect(const std::string& path, bool json) {
    const nigori::CheckpointSummary s = nigori::InspectCheckpointFile(path);
    fmt::print("{}", nigori::InspectReport(path, s, json));
    if (!s.problem.empty()) {
        fmt::print(stderr, "error: {}: {}\n", path, s.problem);
        return 1;
    }
    return 0;
}

int Lineage(const std::vector<std::string>& dirs) {
    try {
        fmt::print("{}", nigori::LineageTree(dirs));
    } catch (const std::exception& e) {
        fmt::print(stderr, "error: {}\n", nigori::ErrorText(e));
        return 1;
    }
    return 0;
}

struct InspectArgs {
    std::string path;
    bool json = false;
};

/// `--max-memory SIZE` of run, resume and branch, into bytes.
void AddMaxMemory(CLI::App* app, double& bytes) {
    app->add_option_function<std::string>(
           "--max-memory",
           [&bytes](const std::string& text) { bytes = nigori::ParseMemorySize(text); },
           "Refuse a case whose estimated memory exceeds SIZE (e.g. 4G, 512M; k, M, G, T "
           "are powers of 1024); the machine's memory, ulimit -v and -d and a cgroup's memory.max "
           "are always checked")
        ->type_name("SIZE")
        ->check(CLI::Validator(
            [](std::string& text) {
                return nigori::ParseMemorySize(text) > 0
                           ? std::string()
                           : "not a memory size: " + text + " (e.g. 4G, 512M, 2000000)";
            },
            "SIZE"));
}

/// --max-steps N of run, resume and branch.
void AddMaxSteps(CLI::App& command, std::int64_t& maxSteps) {
    command
        .add_option("--max-steps", maxSteps,
                    "Stop after N steps, with the last outputs and a checkpoint as at --until "
                    "(a smoke test; a later resume goes on to --until or time.end)")
        ->type_name("N")
        ->check(CLI::NonNegativeNumber);
}

/// Adds `run` with its options and help to app.
CLI::App* AddRunCommand(CLI::App& app, RunArgs& args) {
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
        ->check(StopTime);
    run->add_option("--threads", args.threads,
                    "Number of OpenMP threads (at most four per core); 0: OMP_NUM_THREADS or all "
                    "cores (default). Fewer while other processes keep the cores busy (checked "
                    "four times a second); the results do not depend on the count")
        ->type_name("N")
        ->check(nigori::ThreadCountCheck());
    AddMaxMemory(run, args.maxMemory);
    run->add_flag("-q,--quiet", args.quiet, "Print only warnings and errors (no progress)");
    AddMaxSteps(*run, args.maxSteps);
    run->add_flag("--stop-at-front", args.stopAtFront,
                  "Stop after the step at which the density-current front (the first "
                  "current_front probe) reaches diagnostics.front_reference_x, e.g. the "
                  "shoreline, writing a checkpoint there to branch from");
    run->add_flag("--overwrite", args.overwrite,
                  "Replace an earlier run in OUT (refused without it). Its files are kept in "
                  "OUT/.replaced until the new run has written its first checkpoint, and are put "
                  "back if it ends before");
    run->footer(std::string(RunFooterStart) + "\n" + FieldListHelp() + "\n" + RunFooterEnd);
    return run;
}

/// Adds `resume` with its options and help to app.
CLI::App* AddResumeCommand(CLI::App& app, ResumeArgs& args) {
    CLI::App* resume =
        app.add_subcommand("resume", "Continue a stopped run from its newest valid checkpoint");
    resume->add_option("OUT", args.outDir, "Output directory of the run (nigori run -o)")
        ->required()
        ->check(CLI::ExistingDirectory);
    resume
        ->add_option("--until", args.until,
                     "Stop at this simulated time; default: the --until the run was started "
                     "(or last resumed) with, else time.end of the run's case")
        ->type_name("T")
        ->check(StopTime);
    resume
        ->add_option("--threads", args.threads,
                     "Number of OpenMP threads (at most four per core); 0: OMP_NUM_THREADS or all "
                     "cores (default). Fewer while other processes keep the cores busy (checked "
                     "four times a second); the results do not depend on the count")
        ->type_name("N")
        ->check(nigori::ThreadCountCheck());
    AddMaxMemory(resume, args.maxMemory);
    resume->add_flag("-q,--quiet", args.quiet, "Print only warnings and errors (no progress)");
    AddMaxSteps(*resume, args.maxSteps);
    resume->add_flag("--stop-at-front", args.stopAtFront,
                     "Stop once the density-current front has reached "
                     "diagnostics.front_reference_x (as nigori run --stop-at-front)");
    resume->footer(ResumeFooter);
    return resume;
}

/// Adds `branch` with its options and help to app.
CLI::App* AddBranchCommand(CLI::App& app, BranchArgs& args) {
    CLI::App* branch = app.add_subcommand(
        "branch", "Start a new run from a checkpoint, with changed physics or output settings");
    branch
        ->add_option("CKPT", args.checkpoint,
                     "Checkpoint file, e.g. OUT/checkpoints/checkpoint_<step>.ckpt")
        ->required();
    branch->add_option("-o,--out", args.outDir, "Output directory of the new run (created)")
        ->type_name("OUT2")
        ->required();
    branch
        ->add_option("--set", args.overrides,
                     "Change a setting of the checkpoint's case, e.g. --set time.cfl=0.05 "
                     "(repeatable); state-describing keys are refused")
        ->type_name("KEY=VALUE")
        ->allow_extra_args(false)
        ->take_all();
    branch
        ->add_option("--until", args.until,
                     "Stop at this simulated time instead of time.end of the case")
        ->type_name("T")
        ->check(StopTime);
    branch
        ->add_option("--threads", args.threads,
                     "Number of OpenMP threads (at most four per core); 0: OMP_NUM_THREADS or all "
                     "cores (default). Fewer while other processes keep the cores busy (checked "
                     "four times a second); the results do not depend on the count")
        ->type_name("N")
        ->check(nigori::ThreadCountCheck());
    AddMaxMemory(branch, args.maxMemory);
    branch->add_flag("-q,--quiet", args.quiet, "Print only warnings and errors (no progress)");
    AddMaxSteps(*branch, args.maxSteps);
    branch->footer(BranchFooter);
    return branch;
}

/// Adds `inspect` with its options and help to app.
CLI::App* AddInspectCommand(CLI::App& app, InspectArgs& args) {
    CLI::App* inspect = app.add_subcommand("inspect", "Show what a checkpoint holds");
    inspect->add_option("CKPT", args.path, "Checkpoint file")->required();
    inspect->add_flag("--json", args.json, "Print one JSON object");
    inspect->footer(InspectFooter);
    return inspect;
}

/// Adds `lineage` with its options and help to app.
CLI::App* AddLineageCommand(CLI::App& app, std::vector<std::string>& dirs) {
    CLI::App* lineage =
        app.add_subcommand("lineage", "Show the family tree of runs and their branch points");
    lineage->add_option("OUT", dirs, "Run directories")->required();
    lineage->footer(LineageFooter);
    return lineage;
}

int Resume(const ResumeArgs& args) {
    nigori::RunOptions opt;
    opt.until = args.until;
    opt.threads = args.threads;
    opt.quiet = args.quiet;
    opt.stopAtFront = args.stopAtFront;
    opt.maxMemory = args.maxMemory;
    opt.maxSteps = args.maxSteps;
    return nigori::ResumeRun(args.outDir, opt);
}

int Branch(const BranchArgs& args) {
    nigori::RunOptions opt;
    opt.outDir = args.outDir;
    opt.until = args.until;
    opt.threads = args.threads;
    opt.quiet = args.quiet;
    opt.maxMemory = args.maxMemory;
    opt.maxSteps = args.maxSteps;
    return nigori::BranchRun(args.checkpoint, args.overrides, opt);
}

/// Every subcommand: its parsed arguments, and the CLI::App that tells whether it was given.
struct Commands {
    RunArgs runArgs;
    ResumeArgs resumeArgs;
    BranchArgs branchArgs;
    InspectArgs inspectArgs;
    std::vector<std::string> lineageDirs;
    nigori::cli::RenderArgs renderArgs;
    nigori::cli::ReportArgs reportArgs;
    nigori::shell::ConsoleOptions shellOptions;
    nigori::cli::ServeArgs serveArgs;
    CLI::App* run = nullptr;
    CLI::App* resume = nullptr;
    CLI::App* branch = nullptr;
    CLI::App* inspect = nullptr;
    CLI::App* lineage = nullptr;
    CLI::App* render = nullptr;
    CLI::App* report = nullptr;
    CLI::App* shell = nullptr;
    CLI::App* serve = nullptr;
};

/// Adds every subcommand to app, in the order of the help, binding their options to c.
void AddCommands(CLI::App& app, Commands& c) {
    c.run = AddRunCommand(app, c.runArgs);
    c.resume = AddResumeCommand(app, c.resumeArgs);
    c.branch = AddBranchCommand(app, c.branchArgs);
    c.inspect = AddInspectCommand(app, c.inspectArgs);
    c.lineage = AddLineageCommand(app, c.lineageDirs);
    c.render = nigori::cli::AddRenderCommand(app, c.renderArgs);
    c.report = nigori::cli::AddReportCommand(app, c.reportArgs);
    c.shellOptions.history = "default";
    c.shell = nigori::cli::AddShellCommand(app, c.shellOptions);
    c.serve = nigori::cli::AddServeCommand(app, c.serveArgs);
}

/// Runs the parsed subcommand; returns its exit status.
int Dispatch(const Commands& c) {
    if (c.run->parsed()) return Run(c.runArgs);
    if (c.resume->parsed()) return Resume(c.resumeArgs);
    if (c.branch->parsed()) return Branch(c.branchArgs);
    if (c.inspect->parsed()) return Inspect(c.inspectArgs.path, c.inspectArgs.json);
    if (c.lineage->parsed()) return Lineage(c.lineageDirs);
    if (c.render->parsed()) return nigori::cli::RunRenderCommand(c.renderArgs);
    if (c.report->parsed()) return nigori::cli::RunReportCommand(c.reportArgs);
    if (c.shell->parsed()) return nigori::cli::RunShellCommand(c.shellOptions);
    if (c.serve->parsed()) return nigori::cli::RunServeCommand(c.serveArgs);
    return 1;
}

}  // namespace

namespace {

/// An exception cannot leave an OpenMP parallel region: one thrown inside a stage (out of
/// memory, above all) ends in std::terminate. That becomes a message (on the console and in
/// run.log) and exit 1 instead of an abort (issue 15 item 6); a run directory keeps its newest
/// checkpoint. The run layer catches what a step throws outside the parallel regions itself,
/// naming the stage.
[[noreturn]] void Terminated() {
    const char* what = "an internal error";
    std::string text;
    if (const std::exception_ptr e = std::current_exception()) {
        try {
            std::rethrow_exception(e);
        } catch (const std::bad_alloc&) {
            what = "out of memory";
        } catch (const std::exception& x) {
            try {
                text = x.what();
                what = text.c_str();
            } catch (...) {
            }
        } catch (...) {
        }
    }
    try {
        spdlog::default_logger_raw()->error(
            "{} inside a parallel stage: the run cannot go on; a run directory keeps its newest "
            "checkpoint (continue it where more memory is free with: nigori resume OUT)",
            what);
        spdlog::default_logger_raw()->flush();
    } catch (...) {
        const char fallback[] = "error: out of memory or an internal error; stopped\n";
        (void)!write(STDERR_FILENO, fallback, sizeof fallback - 1);
    }
    std::_Exit(1);
}

}  // namespace

int main(int argc, char** argv) {
    std::set_terminate(Terminated);
    nigori::TuneMalloc();
    CLI::App app{
        "nigori " NIGORI_VERSION
        ": a 2-D incompressible SPH (ISPH) water simulator.\n"
        "Cases are TOML files; results are HDF5/XDMF fields for ParaView and a diagnostics CSV.",
        "nigori"};
    app.set_version_flag("--version", std::string("nigori ") + NIGORI_VERSION);
    app.require_subcommand(1);
    app.footer("Run 'nigori SUBCOMMAND --help' for the options of a subcommand.");
    Commands commands;
    AddCommands(app, commands);

    // Before any parallel region: OMP_NUM_THREADS=100000 would crash libgomp.
    if (const std::string w = nigori::ClampDefaultThreads(); !w.empty())
        std::fprintf(stderr, "warning: %s\n", w.c_str());
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? 0 : 1;
    }
    return Dispatch(commands);
}

#include "serve_cli.h"

#include <fmt/format.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <thread>

#include "run/threads.h"
#include "serve/live_session.h"
#include "serve/recorder.h"
#include "serve/server.h"
#include "serve/watch_source.h"

namespace nigori::cli {

namespace {

constexpr const char* ServeFooter = R"(
Open the address it prints in a browser. One page, no reloads:
  - the live frame of the current branch, drawn by the headless renderer at the page's size:
    field, colour map, style and range chosen on the page; drag to pan, wheel to zoom;
  - plots of the diagnostics as they grow: the front against time (and against t_f where
    the case sets diagnostics.front_reference_x), suspended and deposited sediment with the
    budget error, kinetic energy, dt and PPE iterations, the deposit along the bed;
  - the branches and checkpoints as a tree, each with the settings it changed;
  - controls: run to a time, pause, step, checkpoint, branch from the current state or from
    a checkpoint with other settings (a form of the case keys, checked as --set checks
    them), switch branch, compare two branches, download the frame as PNG, and a console
    that takes any command of nigori shell.
The page and nigori shell drive one session object: every button sends the shell's
command, so a branch made on the page has the state hash of nigori branch from the same
checkpoint with the same --set.

Security: it listens on 127.0.0.1 unless --bind says otherwise. On any other address a
random token is printed once and every request must carry it (the printed address has it);
requests without it get 401. It serves its own page and the files of the run directory it
watches, nothing else.

Movies: every branch's frames are drawn at each output.frame_every of its case (else
output.field_every), as nigori run draws them, into --out DIR/frames/BRANCH/; the page's
"movie" link encodes them into an MP4 (ffmpeg).

Watch: nigori serve RUN_DIR --watch follows a nigori run that another process writes:
frames of its newest field file and plots of diagnostics.csv as it grows; nothing can be
changed from the page.

Examples:
  nigori serve cases/turbid_lock.toml
  nigori serve runs/lock --watch
  nigori serve runs/lock/checkpoints/checkpoint_0000001000.ckpt --set sediment.model=\"model_1\"
  nigori serve cases/mcleod1999.toml --bind 0.0.0.0 --port 8080 --read-only

Exit status: 0 stopped by Ctrl-C (SIGINT) or SIGTERM; 1 the source did not load or the
address could not be bound.)";

}  // namespace

CLI::App* AddServeCommand(CLI::App& app, ServeArgs& a) {
    CLI::App* cmd = app.add_subcommand(
        "serve", "Watch and steer a headless run from a browser (live frame, plots, branches)");
    cmd->add_option("SRC", a.source,
                    "Case file (.toml), checkpoint (.ckpt) or run directory; with --watch, the "
                    "run directory of a nigori run to follow")
        ->required()
        ->check(CLI::ExistingPath);
    cmd->add_option("--set", a.overrides, "Override a setting of SRC, as for nigori run")
        ->type_name("KEY=VALUE")
        ->allow_extra_args(false)
        ->take_all();
    cmd->add_flag("--watch", a.watch,
                  "Follow a nigori run that another process writes (read-only)");
    cmd->add_flag("--read-only", a.readOnly, "Show the session, but refuse every change");
    cmd->add_option("--bind", a.bind,
                    "Address to listen on (default 127.0.0.1); any other than loopback needs "
                    "the printed token on every request")
        ->type_name("ADDR");
    cmd->add_option("--port", a.port, "Port to listen on (default 8765; 0: any free one)")
        ->type_name("PORT")
        ->check(CLI::Range(0, 65535));
    cmd->add_option("--threads", a.threads,
                    "Number of OpenMP threads of the simulation (0: the default); the results do "
                    "not depend on it")
        ->type_name("N")
        ->check(nigori::ThreadCountCheck());
    cmd->add_option("--out", a.out,
                    "Directory of the branches' movie frames (frames/BRANCH/) and movies "
                    "(movies/BRANCH.mp4); default: a temporary one, removed when it stops")
        ->type_name("DIR");
    cmd->footer(ServeFooter);
    return cmd;
}

int RunServeCommand(const ServeArgs& a) {
    // SIGINT and SIGTERM go to one thread that stops the server: blocked here, before any
    // other thread starts, so every thread inherits the mask.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    std::unique_ptr<serve::FrameRecorder> recorder;
    std::unique_ptr<serve::Source> source;
    std::string temporary;  // the default --out, removed at the end
    int status = 0;
    std::atomic<bool> stopping{false}, finished{false};
    serve::ServerOptions so;
    so.bind = a.bind;
    so.port = a.port;
    try {
        if (a.watch) {
            if (!a.overrides.empty()) {
                std::fprintf(stderr,
                             "error: --watch reads a run as it is; --set cannot change it\n");
                return 1;
            }
            source = std::make_unique<serve::WatchSource>(a.source);
            so.roots.push_back(a.source);
        } else {
            std::string out = a.out;
            if (out.empty()) {
                temporary = out = (std::filesystem::temp_directory_path() /
                                   fmt::format("nigori-serve-{}", getpid()))
                                      .string();
            }
            recorder = std::make_unique<serve::FrameRecorder>(out);
            so.roots.push_back(out);
            serve::LiveOptions lo;
            lo.recorder = recorder.get();
            lo.source = a.source;
            lo.overrides = a.overrides;
            lo.threads = a.threads;
            lo.readOnly = a.readOnly;
            std::fprintf(stderr, "nigori serve: loading %s\n", a.source.c_str());
            source = std::make_unique<serve::LiveSession>(lo);
        }
        if (!serve::IsLoopback(a.bind)) so.token = serve::NewToken();
        serve::Server server(*source, so);
        const std::string host = a.bind == "0.0.0.0" || a.bind == "::" ? "HOST" : a.bind;
        std::string url = fmt::format("http://{}:{}/", host, server.Port());
        if (!so.token.empty()) url += "?token=" + so.token;
        std::printf("serving on %s%s\n", url.c_str(),
                    host == "HOST" ? " (HOST: an address of this machine)" : "");
        std::printf("(Ctrl-C stops)\n");
        std::fflush(stdout);
        std::thread stopper([&] {
            int sig = 0;
            sigwait(&signals, &sig);
            if (stopping.exchange(true)) return;  // woken by the end of Serve()
            server.Stop();
            std::fprintf(stderr, "nigori serve: stopping (Ctrl-C again ends it at once)\n");
            sigwait(&signals, &sig);  // a second signal: do not wait for the session
            if (!finished) std::_Exit(130);
        });
        server.Serve();
        // Stopped by a signal, or the server failed: wake the stopper, which waits for one.
        stopping = true;
        finished = true;
        pthread_kill(stopper.native_handle(), SIGTERM);
        stopper.join();
        std::printf("nigori serve: stopped\n");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        status = 1;
    }
    // The session before the recorder it draws into; a temporary --out goes with them.
    source.reset();
    recorder.reset();
    std::error_code ec;
    if (!temporary.empty()) std::filesystem::remove_all(temporary, ec);
    return status;
}

}  // namespace nigori::cli

// nigori serve's server: the token, path traversal, bounded bodies, clients that stall or
// vanish mid-stream, ten clients at once, frames and rows, the watch of a run directory, and a
// branch made through the API that equals nigori branch from the same checkpoint.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "../replay/replay_test_support.h"
#include "render/png_io.h"
#include "replay/checkpoint.h"
#include "run/run_directory.h"
#include "serve/live_session.h"
#include "serve/recorder.h"
#include "serve/server.h"
#include "serve/watch_source.h"
// After Eigen (through the headers above): httplib.h brings resolv.h, whose _res macro breaks
// Eigen's products.
#include <httplib.h>

namespace nigori {
namespace {

using json = nlohmann::json;
using replaytest::TempDir;
using replaytest::WriteFile;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

/// The small dam break made turbid: a Model-2 suspension, so a branch can switch models.
std::string TurbidDamToml() {
    std::string t = replaytest::SmallDamBreakToml();
    t.replace(t.find("box = [0.0, 0.0, 0.146, 0.292]\n"), 31,
              "box = [0.0, 0.0, 0.146, 0.292]\nconcentration = 0.01\n");
    return t + "[sediment]\nmodel = \"model_2\"\nd50 = 1e-4\n";
}

/// A server on a free port of 127.0.0.1 over a source, serving on a thread.
class Running {
  public:
    Running(serve::Source& s, serve::ServerOptions o = {}) {
        o.port = 0;
        server = std::make_unique<serve::Server>(s, o);
        thread = std::thread([this] { server->Serve(); });
        for (int k = 0; k < 200; ++k) {  // until it answers
            httplib::Client c("127.0.0.1", server->Port());
            if (c.Get("/api/state?token=" + o.token)) break;
            std::this_thread::sleep_for(10ms);
        }
    }
    ~Running() {
        server->Stop();
        thread.join();
    }
    httplib::Client Client() const {
        httplib::Client c("127.0.0.1", server->Port());
        c.set_read_timeout(120, 0);
        c.set_default_headers({{"X-Nigori-Request", "1"}});  // as the page sends it
        return c;
    }
    int Port() const { return server->Port(); }

  private:
    std::unique_ptr<serve::Server> server;
    std::thread thread;
};

/// Sends a command and waits for it; its answer.
json Command(httplib::Client& c, const std::string& line) {
    const auto r = c.Post("/api/command?wait=300", line, "text/plain");
    EXPECT_TRUE(r) << line;
    if (!r) return {};
    EXPECT_EQ(r->status, 200) << line << ": " << r->body;
    return json::parse(r->body);
}

json State(httplib::Client& c) {
    const auto r = c.Get("/api/state");
    EXPECT_TRUE(r && r->status == 200);
    return r ? json::parse(r->body) : json{};
}

json BranchOf(const json& state, const std::string& name) {
    for (const json& b : state["branches"])
        if (b["name"] == name) return b;
    ADD_FAILURE() << "no branch " << name << " in " << state.dump();
    return {};
}

/// A raw TCP connection that asks for the event stream and then does as told.
int OpenStream(int port) {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
    if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        close(fd);
        return -1;
    }
    const std::string req = "GET /api/events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
    EXPECT_EQ(write(fd, req.data(), req.size()), static_cast<ssize_t>(req.size()));
    return fd;
}

class Serve : public ::testing::Test {
  protected:
    void SetUp() override {
        casePath = dir / "dam.toml";
        WriteFile(casePath, TurbidDamToml());
    }
    serve::LiveOptions Options() const {
        serve::LiveOptions o;
        o.source = casePath.string();
        o.threads = 1;
        return o;
    }
    TempDir dir;
    fs::path casePath;
};

TEST(ServeFiles, OnlyPlainFilesBelowTheRootAreServed) {
    TempDir dir;
    const fs::path root = dir / "run";
    fs::create_directories(root / "frames");
    WriteFile(root / "frames" / "a.png", "png");
    WriteFile(dir / "secret.txt", "secret");
    fs::create_symlink(dir / "secret.txt", root / "link.txt");
    fs::create_directory_symlink(dir.path, root / "up");
    const std::string r = root.string();
    EXPECT_EQ(serve::ResolveServedFile(r, "frames/a.png", "/files/frames/a.png"),
              (root / "frames" / "a.png").string());
    for (const auto& [rel, target] : std::vector<std::pair<std::string, std::string>>{
             {"../secret.txt", "/files/../secret.txt"},
             {"frames/../../secret.txt", "/files/frames/../../secret.txt"},
             {"../secret.txt", "/files/%2e%2e/secret.txt"},
             {"frames/a.png", "/files/frames%2Fa.png"},
             {"frames/a.png", "/files/frames%5ca.png"},
             {"/etc/passwd", "/files//etc/passwd"},
             {"frames\\a.png", "/files/frames\\a.png"},
             {"link.txt", "/files/link.txt"},
             {"up/secret.txt", "/files/up/secret.txt"},
             {".hidden", "/files/.hidden"},
             {"frames", "/files/frames"},
             {"frames//a.png", "/files/frames//a.png"},
             {"missing.png", "/files/missing.png"}}) {
        EXPECT_EQ(serve::ResolveServedFile(r, rel, target), "") << rel << " " << target;
    }
}

TEST_F(Serve, TokenIsNeededOffLoopbackAndChecked) {
    serve::LiveSession live(Options());
    serve::ServerOptions o;
    o.token = serve::NewToken();
    ASSERT_EQ(o.token.size(), 32u);
    EXPECT_NE(o.token, serve::NewToken());
    Running server(live, o);
    httplib::Client c = server.Client();
    for (const char* path : {"/", "/api/state", "/api/frame.png", "/assets/app.js"}) {
        const auto r = c.Get(path);
        ASSERT_TRUE(r);
        EXPECT_EQ(r->status, 401) << path;
    }
    EXPECT_EQ(c.Get("/api/state?token=0123")->status, 401);
    EXPECT_EQ(c.Post("/api/command", "run 1", "text/plain")->status, 401);
    EXPECT_EQ(c.Get(("/api/state?token=" + o.token).c_str())->status, 200);
    httplib::Headers h = {{"Authorization", "Bearer " + o.token}};
    EXPECT_EQ(c.Get("/api/state", h)->status, 200);
    // The page's address sets a cookie, with which its scripts and styles load.
    const auto page = c.Get(("/?token=" + o.token).c_str());
    ASSERT_EQ(page->status, 200);
    const std::string cookie = page->get_header_value("Set-Cookie");
    EXPECT_EQ(cookie.rfind("nigori_token=" + o.token + ";", 0), 0u) << cookie;
    EXPECT_NE(cookie.find("HttpOnly"), std::string::npos);
    EXPECT_NE(cookie.find("SameSite=Strict"), std::string::npos);
    httplib::Headers withCookie = {{"Cookie", "other=1; nigori_token=" + o.token}};
    EXPECT_EQ(c.Get("/assets/app.js", withCookie)->status, 200);
    EXPECT_EQ(c.Get("/assets/app.js", {{"Cookie", "nigori_token=wrong"}})->status, 401);
    EXPECT_TRUE(serve::IsLoopback("127.0.0.1"));
    EXPECT_TRUE(serve::IsLoopback("::1"));
    EXPECT_FALSE(serve::IsLoopback("0.0.0.0"));
    EXPECT_FALSE(serve::IsLoopback("192.168.1.2"));
}

TEST_F(Serve, BadRequestsAreRefusedAndTheSessionGoesOn) {
    serve::LiveSession live(Options());
    Running server(live);
    httplib::Client c = server.Client();
    // Bodies: the server's bound, then the command line's.
    EXPECT_EQ(c.Post("/api/command", std::string(100 * 1024, 'x'), "text/plain")->status, 413);
    EXPECT_EQ(c.Post("/api/command", "status " + std::string(5000, 'x'), "text/plain")->status,
              413);
    EXPECT_EQ(c.Post("/api/command", "status\nrun 1\n", "text/plain")->status, 400);
    EXPECT_EQ(c.Get("/api/frame.png?w=100000")->status, 400);
    EXPECT_EQ(c.Get("/api/frame.png?field=nonsense")->status, 400);
    EXPECT_EQ(c.Get("/api/frame.png?view=1,0,0,1")->status, 400);
    EXPECT_EQ(c.Get("/api/frame.png?view=-1e308,1e308,0,1")->status, 400);
    EXPECT_EQ(c.Get("/api/frame.png?w=%ff")->status, 400);  // not UTF-8 in the message
    EXPECT_EQ(c.Get("/api/rows?branch=%ff")->status, 404);
    EXPECT_EQ(c.Get("/api/rows?from=1e300")->status, 400);
    EXPECT_EQ(c.Post("/api/command?wait=x", "step 1", "text/plain")->status, 400);
    EXPECT_EQ(Command(c, std::string("status \xff"))["state"], "failed");
    EXPECT_EQ(Command(c, "branch .. time.cfl=0.05")["state"], "failed");
    EXPECT_EQ(c.Get("/api/rows?branch=nobody")->status, 404);
    EXPECT_EQ(c.Get("/files/../../etc/passwd")->status, 404);
    EXPECT_EQ(c.Get("/nothing")->status, 404);
    // A command the shell refuses fails with the shell's message; the session goes on.
    const json bad = Command(c, "set time.cfl -1");
    EXPECT_EQ(bad["state"], "failed");
    EXPECT_NE(bad["output"].get<std::string>().find("time.cfl"), std::string::npos) << bad;
    EXPECT_EQ(Command(c, "step 2")["state"], "done");
    EXPECT_EQ(BranchOf(State(c), "main")["step"], 2);  // "step 1" of wait=x never ran
}

TEST_F(Serve, CrossSiteRequestsAreRefused) {
    serve::LiveSession live(Options());
    Running server(live);
    httplib::Client bare("127.0.0.1", server.Port());  // no X-Nigori-Request header
    EXPECT_EQ(bare.Post("/api/command", "step 1", "text/plain")->status, 403);
    EXPECT_EQ(bare.Post("/api/pause", "", "text/plain")->status, 403);
    EXPECT_EQ(bare.Get("/api/state")->status, 200);
    // DNS rebinding: a page of evil.example that resolves to 127.0.0.1.
    EXPECT_EQ(bare.Get("/api/state", {{"Host", "evil.example:8765"}})->status, 403);
    EXPECT_EQ(bare.Get("/api/state", {{"Host", "localhost:8765"}})->status, 200);
    EXPECT_TRUE(serve::LoopbackHost("[::1]:8765"));
    EXPECT_TRUE(serve::LoopbackHost("127.0.0.1"));
    EXPECT_FALSE(serve::LoopbackHost("127.0.0.1.evil.example"));
    EXPECT_FALSE(serve::LoopbackHost("10.0.0.1:80"));
    std::uint64_t v = 0;
    EXPECT_EQ(BranchOf(json::parse(live.State(v)), "main")["step"], 0);
}

TEST_F(Serve, RequestsBeyondTheRateAreRefused) {
    serve::LiveSession live(Options());
    serve::ServerOptions o;
    o.requestsPerSecond = 0.5;
    o.burst = 5;
    Running server(live, o);  // its start-up request takes one of the five
    httplib::Client c = server.Client();
    std::vector<int> status;
    for (int k = 0; k < 6; ++k) status.push_back(c.Get("/api/state")->status);
    EXPECT_EQ(status, (std::vector<int>{200, 200, 200, 200, 429, 429}));
    std::this_thread::sleep_for(2100ms);  // one more is allowed after 2 s
    EXPECT_EQ(c.Get("/api/state")->status, 200);
    EXPECT_EQ(c.Get("/api/state")->status, 429);
}

TEST_F(Serve, ReadOnlyRefusesChanges) {
    serve::LiveOptions o = Options();
    o.readOnly = true;
    serve::LiveSession live(o);
    Running server(live);
    httplib::Client c = server.Client();
    EXPECT_EQ(c.Post("/api/command", "run 1", "text/plain")->status, 403);
    EXPECT_EQ(c.Post("/api/pause", "", "text/plain")->status, 403);
    const json s = State(c);
    EXPECT_TRUE(s["readOnly"].get<bool>());
    EXPECT_EQ(c.Get("/api/frame.png?w=64&h=48")->status, 200);
}

// A port a server listens on is refused to a second one (httplib's default SO_REUSEPORT let
// two bind it and split the requests between them).
TEST_F(Serve, APortInUseIsRefused) {
    serve::LiveSession live(Options());
    Running first(live);
    serve::ServerOptions o;
    o.port = first.Port();
    try {
        serve::Server second(live, o);
        ADD_FAILURE() << "a second server bound port " << o.port;
    } catch (const std::runtime_error& e) {
        EXPECT_TRUE(replaytest::Contains(e.what(), "cannot bind")) << e.what();
    }
}

TEST_F(Serve, FramesRowsAndDepositOfTheLiveState) {
    serve::LiveSession live(Options());
    Running server(live);
    httplib::Client c = server.Client();
    ASSERT_EQ(Command(c, "run until 0.05")["state"], "done");
    const auto r = c.Get("/api/frame.png?w=320&h=200&field=concentration");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    EXPECT_EQ(r->get_header_value("Content-Type"), "image/png");
    EXPECT_EQ(r->get_header_value("X-Nigori-Branch"), "main");
    EXPECT_NEAR(std::stod(r->get_header_value("X-Nigori-Time")), 0.05, 1e-9);
    const fs::path png = dir / "frame.png";
    WriteFile(png, r->body);
    const render::Image img = render::ReadPng(png.string());
    EXPECT_EQ(img.width, 320);
    EXPECT_EQ(img.height, 200);
    // Pixels of the colour map: neither white background nor grey walls.
    int coloured = 0;
    for (std::size_t k = 0; k + 3 < img.rgba.size(); k += 4) {
        const int r8 = img.rgba[k], g8 = img.rgba[k + 1], b8 = img.rgba[k + 2];
        if (std::max({r8, g8, b8}) - std::min({r8, g8, b8}) > 40) ++coloured;
    }
    EXPECT_GT(coloured, 320 * 200 / 50);

    const json s = State(c);
    const json main = BranchOf(s, "main");
    const auto rows = c.Get("/api/rows?branch=main");
    ASSERT_TRUE(rows);
    const std::string& text = rows->body;
    EXPECT_EQ(text.rfind("time,step,dt,", 0), 0u) << text;
    EXPECT_EQ(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')),
              main["rows"].get<std::size_t>() + 1);
    EXPECT_GE(main["rows"].get<int>(), 6);  // t = 0, 0.01, ..., 0.05
    const auto from = c.Get("/api/rows?branch=main&from=5");
    EXPECT_EQ(std::count(from->body.begin(), from->body.end(), '\n'),
              main["rows"].get<int>() - 5 + 1);
    const auto deposit = c.Get("/api/deposit");
    ASSERT_TRUE(deposit);
    EXPECT_EQ(deposit->body.rfind("x,y,mass_per_area\n", 0), 0u);
    EXPECT_GT(std::count(deposit->body.begin(), deposit->body.end(), '\n'), 20);
}

TEST_F(Serve, BranchFromThePageEqualsNigoriBranch) {
    const fs::path ckpt = dir / "at005.ckpt";
    serve::LiveSession live(Options());
    Running server(live);
    httplib::Client c = server.Client();
    ASSERT_EQ(Command(c, "run until 0.05")["state"], "done");
    ASSERT_EQ(Command(c, "checkpoint " + ckpt.string())["state"], "done");
    // What the page's branch form sends: a string value quoted, from the checkpoint.
    const json b = Command(c, "branch m1 'sediment.model=\"model_1\"' --from " + ckpt.string());
    ASSERT_EQ(b["state"], "done") << b;
    ASSERT_EQ(Command(c, "switch m1")["state"], "done");
    ASSERT_EQ(Command(c, "run until 0.1")["state"], "done");
    const json s = State(c);
    const json m1 = BranchOf(s, "m1");
    EXPECT_EQ(m1["fromBranch"], "main");
    EXPECT_EQ(m1["fromCheckpoint"], ckpt.string());
    ASSERT_EQ(m1["changes"].size(), 1u);
    EXPECT_EQ(m1["changes"][0]["path"], "sediment.model");
    EXPECT_EQ(m1["changes"][0]["after"], "\"model_1\"");
    EXPECT_EQ(s["checkpoints"].size(), 1u);

    const fs::path out = dir / "branched";
    const replaytest::Command n = replaytest::RunNigori(
        {"branch", ckpt.string(), "-o", out.string(), "--set", "sediment.model=\"model_1\"",
         "--until", "0.1", "--threads", "1", "-q"},
        dir / "branch.log");
    ASSERT_EQ(n.exitCode, 0) << n.output;
    const auto files = ListCheckpoints((out / "checkpoints").string());
    ASSERT_FALSE(files.empty());
    EXPECT_EQ(m1["hash"].get<std::string>(),
              HashText(ReadCheckpointFile(files.back().path).stateHash));
}

TEST_F(Serve, StalledAndVanishedClientsNeverHoldUpTheSimulation) {
    serve::LiveSession live(Options());
    serve::ServerOptions o;
    o.maxStreams = 4;
    Running server(live, o);
    // Three streams that never read, and many that read a little and vanish.
    std::vector<int> stalled;
    for (int k = 0; k < 3; ++k) stalled.push_back(OpenStream(server.Port()));
    // Four vanish one after another, each after its first state; the bound is four streams, so
    // each can open only once the one before it is let go (at that stream's next write).
    for (int k = 0; k < 4; ++k) {
        bool opened = false;
        for (int attempt = 0; attempt < 50 && !opened; ++attempt) {
            const int fd = OpenStream(server.Port());
            ASSERT_GE(fd, 0);
            char buf[256];
            const ssize_t got = read(fd, buf, sizeof buf);  // the headers and the first state
            opened = got > 0 && std::string(buf, static_cast<std::size_t>(got)).find("200 OK") !=
                                    std::string::npos;
            close(fd);
            if (!opened) std::this_thread::sleep_for(100ms);  // 503: all four are taken
        }
        EXPECT_TRUE(opened) << "stream " << k;
    }
    httplib::Client c = server.Client();
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_EQ(Command(c, "run until 0.1")["state"], "done");
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_LT(seconds, 60);
    // The vanished streams were let go: a fourth can open (the bound is four).
    std::this_thread::sleep_for(1500ms);  // a stream notices its client's end at its next write
    const int fd = OpenStream(server.Port());
    char buf[512];
    const ssize_t n = read(fd, buf, sizeof buf);
    ASSERT_GT(n, 0);
    EXPECT_NE(std::string(buf, static_cast<std::size_t>(n)).find("200 OK"), std::string::npos);
    close(fd);
    for (int s : stalled) close(s);
}

TEST_F(Serve, TenClientsAtOnceSeeTheSameState) {
    serve::LiveSession live(Options());
    Running server(live);
    httplib::Client c = server.Client();
    ASSERT_EQ(Command(c, "step 3")["state"], "done");
    std::vector<std::string> seen(10);
    std::vector<std::thread> clients;
    for (int k = 0; k < 10; ++k) {
        clients.emplace_back([&, k] {
            httplib::Client ck = server.Client();
            const auto r = ck.Get("/api/state");
            if (r) seen[k] = r->body;
            ck.Get("/api/frame.png?w=200&h=120");
        });
    }
    for (auto& t : clients) t.join();
    for (int k = 1; k < 10; ++k) EXPECT_EQ(seen[k], seen[0]);
    EXPECT_EQ(BranchOf(json::parse(seen[0]), "main")["step"], 3);
}

TEST_F(Serve, PauseStopsARunAfterItsStep) {
    serve::LiveSession live(Options());
    const std::uint64_t id = live.Submit("run until 1");
    const std::uint64_t queued = live.Submit("step 1");
    std::this_thread::sleep_for(300ms);
    live.Pause();
    const serve::CommandOutcome r = live.Wait(id, 60s);
    EXPECT_EQ(r.state, serve::CommandOutcome::State::Done) << r.output;
    EXPECT_NE(r.output.find("interrupted"), std::string::npos) << r.output;
    EXPECT_EQ(live.Wait(queued, 1s).state, serve::CommandOutcome::State::Dropped);
    std::uint64_t v = 0;
    const json s = json::parse(live.State(v));
    EXPECT_LT(BranchOf(s, "main")["time"].get<double>(), 1.0);
}

TEST_F(Serve, MovieOfABranchFromTheFramesAtItsOutputTimes) {
    serve::FrameRecorder recorder((dir / "out").string());
    serve::LiveOptions o = Options();
    o.recorder = &recorder;
    serve::LiveSession live(o);
    Running server(live);
    httplib::Client c = server.Client();
    EXPECT_EQ(c.Get("/api/movie.mp4?branch=nobody")->status, 404);
    ASSERT_EQ(Command(c, "run until 0.05")["state"], "done");  // field_every 0.025
    ASSERT_EQ(Command(c, "branch b time.cfl=0.05")["state"], "done");
    ASSERT_EQ(Command(c, "switch b")["state"], "done");
    ASSERT_EQ(Command(c, "run until 0.075")["state"], "done");
    const auto movie = c.Get("/api/movie.mp4?branch=main&fps=5");
    ASSERT_TRUE(movie);
    ASSERT_EQ(movie->status, 200) << movie->body;
    EXPECT_EQ(movie->body.substr(4, 4), "ftyp");  // an MP4 file
    const fs::path frames = dir / "out" / "frames";
    for (const char* f : {"main/frame_00000.png", "main/frame_00001.png", "main/frame_00002.png",
                          "b/frame_00002.png", "b/frame_00003.png"})
        EXPECT_TRUE(fs::exists(frames / f)) << f;
    EXPECT_FALSE(fs::exists(frames / "main" / "frame_00003.png"));
    EXPECT_EQ(c.Get("/api/movie.mp4?fps=1000")->status, 400);
    // Back to 0.025 s on main: its later frames go, and come again as it runs on.
    ASSERT_EQ(Command(c, "switch main")["state"], "done");
    ASSERT_EQ(Command(c, "load " + casePath.string())["state"], "done");
    recorder.Flush();
    EXPECT_FALSE(fs::exists(frames / "main" / "frame_00001.png"));
    ASSERT_EQ(c.Get("/api/movie.mp4")->status, 200);
    EXPECT_EQ(recorder.Dropped(), 0);
}

TEST_F(Serve, ASourceThatDoesNotLoadIsAnError) {
    serve::LiveOptions o = Options();
    o.overrides = {"time.cfl=-1"};
    try {
        serve::LiveSession live(o);
        FAIL() << "loaded";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("time.cfl"), std::string::npos) << e.what();
    }
}

TEST_F(Serve, WatchFollowsARunDirectory) {
    const fs::path run = dir / "run";
    const replaytest::Command r = replaytest::RunNigori(
        {"run", casePath.string(), "-o", run.string(), "--until", "0.05", "-q", "--threads", "1"},
        dir / "run.log");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    serve::WatchSource watch(run.string());
    serve::ServerOptions o;
    o.roots = {run.string()};
    Running server(watch, o);
    httplib::Client c = server.Client();
    const json s = State(c);
    EXPECT_EQ(s["mode"], "watch");
    EXPECT_TRUE(s["readOnly"].get<bool>());
    EXPECT_EQ(BranchOf(s, "run")["rows"], 6);
    EXPECT_EQ(c.Post("/api/command", "run 1", "text/plain")->status, 403);
    const auto f = c.Get("/api/frame.png?w=200&h=100");
    ASSERT_TRUE(f);
    EXPECT_EQ(f->status, 200) << f->body;
    EXPECT_NEAR(std::stod(f->get_header_value("X-Nigori-Time")), 0.05, 1e-9);
    EXPECT_EQ(c.Get("/files/diagnostics.csv")->status, 200);
    EXPECT_EQ(c.Get("/api/movie.mp4")->status, 404);  // the run draws no frames
    EXPECT_EQ(c.Get("/files/../dam.toml")->status, 404);
    // The run goes on in another process: the watch sees the new rows.
    const replaytest::Command more = replaytest::RunNigori(
        {"resume", run.string(), "--until", "0.08", "-q", "--threads", "1"}, dir / "resume.log");
    ASSERT_EQ(more.exitCode, 0) << more.output;
    json later;
    for (int k = 0; k < 50; ++k) {
        later = State(c);
        if (BranchOf(later, "run")["rows"] == 9) break;
        std::this_thread::sleep_for(100ms);
    }
    EXPECT_EQ(BranchOf(later, "run")["rows"], 9);
    EXPECT_THROW(serve::WatchSource((dir / "nothing").string()), std::runtime_error);
}

}  // namespace
}  // namespace nigori

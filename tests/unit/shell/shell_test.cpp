// nigori shell through the nigori executable: a scripted session on stdin (load, run,
// checkpoint, branch, switch, render, diff), errors that leave the session usable, --script
// stopping at the first error, Ctrl-C (SIGINT) during run, and a branch run in the shell that
// equals nigori branch; plus tab completion.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "../replay/replay_test_support.h"
#include "render/png_io.h"
#include "replay/checkpoint.h"
#include "run/run_directory.h"
#include "shell/console.h"

extern char** environ;

namespace nigori {
namespace {

using replaytest::Contains;
using replaytest::ReadFile;
using replaytest::TempDir;
using replaytest::WriteFile;
namespace fs = std::filesystem;

using replaytest::Command;

/// Starts nigori with args, stdin from input, stdout and stderr into log; returns the pid.
pid_t Start(const std::vector<std::string>& args, const fs::path& input, const fs::path& log) {
    return replaytest::StartNigori(args, log, input);
}

Command Wait(pid_t pid, const fs::path& log) { return replaytest::WaitNigori(pid, log); }

/// Runs nigori with the given stdin text.
Command RunNigori(const std::vector<std::string>& args, const std::string& input,
                  const fs::path& dir) {
    WriteFile(dir / "stdin.txt", input);
    return Wait(Start(args, dir / "stdin.txt", dir / "log.txt"), dir / "log.txt");
}

/// The hash after "state hash " in the n-th (from 0) such line of output.
std::string StateHash(const std::string& output, std::size_t n = 0) {
    std::size_t at = 0;
    for (std::size_t k = 0; k <= n; ++k) {
        at = output.find("state hash ", k == 0 ? 0 : at + 1);
        if (at == std::string::npos) return "";
    }
    return output.substr(at + 11, 16);
}

class Shell : public ::testing::Test {
  protected:
    void SetUp() override {
        casePath = dir / "dam.toml";
        WriteFile(casePath, replaytest::SmallDamBreakToml());
    }
    TempDir dir;
    fs::path casePath;
};

TEST_F(Shell, ScriptedSessionRunsBranchesRendersAndDiffs) {
    const fs::path png = dir / "frame.png";
    const std::string input = "load " + casePath.string() +
                              "\n"
                              "run 0.03\n"
                              "checkpoint c1\n"
                              "branch slow time.cfl=0.05\n"
                              "branches\n"
                              "switch slow\n"
                              "run 0.02\n"
                              "status\n"
                              "render " +
                              png.string() +
                              " --field velocity --size 400x200\n"
                              "diff main slow\n"
                              "quit\n";
    const Command c = RunNigori({"shell", "--threads", "1"}, input, dir.path);
    EXPECT_EQ(c.exitCode, 0) << c.output;
    EXPECT_TRUE(Contains(c.output, "main: case 'small_dam'")) << c.output;
    EXPECT_TRUE(Contains(c.output, "checkpoint c1: main at t = 0.03 s")) << c.output;
    EXPECT_TRUE(Contains(c.output, "time.cfl: 0.1 -> 0.05")) << c.output;
    EXPECT_TRUE(Contains(c.output, "* main")) << c.output;
    EXPECT_TRUE(Contains(c.output, "on branch slow")) << c.output;
    EXPECT_TRUE(Contains(c.output, "branch slow: case 'small_dam'")) << c.output;
    EXPECT_TRUE(Contains(c.output, "time 0.05 s")) << c.output;
    EXPECT_TRUE(Contains(c.output, "front: front_x")) << c.output;
    EXPECT_TRUE(Contains(c.output, "setting time.cfl: 0.1 -> 0.05")) << c.output;
    EXPECT_TRUE(Contains(c.output, "front front_x")) << c.output;
    EXPECT_TRUE(Contains(c.output, "different times")) << c.output;
    EXPECT_TRUE(Contains(c.output, "  velocity ")) << c.output;
    ASSERT_TRUE(fs::exists(png)) << c.output;
    const render::Image img = render::ReadPng(png.string());
    EXPECT_EQ(img.width, 400);
    EXPECT_EQ(img.height, 200);
}

TEST_F(Shell, ErrorsGiveAMessageAndTheSessionGoesOn) {
    const std::string input =
        "status\n"
        "load " +
        casePath.string() +
        "\n"
        "frobnicate 3\n"
        "get time.nonsense\n"
        "set time.cfl -1\n"
        "set particles.spacing 0.01\n"
        "run soon\n"
        "switch nowhere\n"
        "step 2\n"
        "status\n";
    const Command c = RunNigori({"shell", "--threads", "1"}, input, dir.path);
    EXPECT_EQ(c.exitCode, 1) << c.output;  // piped input with failed commands
    EXPECT_TRUE(Contains(c.output, "no simulation loaded: load CASE.toml")) << c.output;
    EXPECT_TRUE(Contains(c.output, "unknown command 'frobnicate'")) << c.output;
    EXPECT_TRUE(Contains(c.output, "no setting 'time.nonsense'")) << c.output;
    EXPECT_TRUE(Contains(c.output, "time.cfl: -1.0 is out of range")) << c.output;
    EXPECT_TRUE(Contains(c.output, "particles.spacing describe(s) the particle set")) << c.output;
    EXPECT_TRUE(Contains(c.output, "expected a number, got 'soon'")) << c.output;
    EXPECT_TRUE(Contains(c.output, "no branch 'nowhere'")) << c.output;
    // Still usable: the steps were taken, with the settings unchanged.
    EXPECT_TRUE(Contains(c.output, "main: 2 step(s)")) << c.output;
    EXPECT_TRUE(Contains(c.output, "step 2, dt")) << c.output;
    EXPECT_FALSE(StateHash(c.output).empty()) << c.output;
}

TEST_F(Shell, ScriptStopsAtTheFirstError) {
    const fs::path script = dir / "session.txt";
    WriteFile(script, "# a comment\nstep 1\nset time.cfl 7\nstatus\n");
    const Command c = RunNigori(
        {"shell", casePath.string(), "--threads", "1", "--script", script.string()}, "", dir.path);
    EXPECT_EQ(c.exitCode, 1) << c.output;
    EXPECT_TRUE(Contains(c.output, "error: " + script.string() + ":3: set:")) << c.output;
    EXPECT_FALSE(Contains(c.output, "state hash")) << c.output;  // status never ran
}

TEST_F(Shell, CtrlCDuringRunReturnsToThePrompt) {
    WriteFile(dir / "stdin.txt", "load " + casePath.string() + "\nrun 100\nstatus\nstep 1\nquit\n");
    const fs::path log = dir / "log.txt";
    const pid_t pid = Start({"shell", "--threads", "1"}, dir / "stdin.txt", log);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!Contains(ReadFile(log), "Ctrl-C stops") && std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // some steps
    kill(pid, SIGINT);
    const Command c = Wait(pid, log);
    EXPECT_EQ(c.exitCode, 0) << c.output;
    const std::size_t stopped = c.output.find("interrupted at t = ");
    ASSERT_NE(stopped, std::string::npos) << c.output;
    EXPECT_NE(c.output.find("state hash", stopped), std::string::npos) << c.output;
    EXPECT_NE(c.output.find("main: 1 step(s)", stopped), std::string::npos) << c.output;
}

TEST_F(Shell, BranchEqualsNigoriBranchAndRunsContinueExactly) {
    const fs::path saved = dir / "saved";
    const std::string input = "load " + casePath.string() +
                              "\n"
                              "run until 0.05\n"
                              "save " +
                              saved.string() +
                              "\n"
                              "branch b time.cfl=0.05\n"
                              "switch b\n"
                              "run until 0.1\n"
                              "status\n"
                              "switch main\n"
                              "run 0.05\n"
                              "status\n";
    const Command c = RunNigori({"shell", "--threads", "1"}, input, dir.path);
    ASSERT_EQ(c.exitCode, 0) << c.output;
    const auto files = ListCheckpoints((saved / "checkpoints").string());
    ASSERT_EQ(files.size(), 1u) << c.output;
    for (const char* name : {"case.resolved.toml", "lineage.toml", "diagnostics.csv", "energy.csv",
                             "fields/fields.xmf", "run.log"})
        EXPECT_TRUE(fs::exists(saved / name)) << name;

    // nigori branch from the saved checkpoint with the same --set.
    const fs::path branched = dir / "branched";
    const Command b = RunNigori({"branch", files[0].path, "-o", branched.string(), "--set",
                                 "time.cfl=0.05", "--until", "0.1", "--threads", "1", "-q"},
                                "", dir.path);
    ASSERT_EQ(b.exitCode, 0) << b.output;
    const auto out = ListCheckpoints((branched / "checkpoints").string());
    ASSERT_FALSE(out.empty());
    EXPECT_EQ(StateHash(c.output, 0), HashText(ReadCheckpointFile(out.back().path).stateHash))
        << c.output;

    // main, stopped at 0.05 s (an output time) and run on, equals one run to 0.1 s.
    const fs::path straight = dir / "straight";
    const Command r = RunNigori({"run", casePath.string(), "-o", straight.string(), "--until",
                                 "0.1", "--threads", "1", "-q"},
                                "", dir.path);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const auto s = ListCheckpoints((straight / "checkpoints").string());
    EXPECT_EQ(StateHash(c.output, 1), HashText(ReadCheckpointFile(s.back().path).stateHash))
        << c.output;
    // The saved energy.csv (the shell's rows to 0.05 s) is the run's up to then.
    const std::string savedEnergy = ReadFile(saved / "energy.csv");
    EXPECT_GT(std::count(savedEnergy.begin(), savedEnergy.end(), '\n'), 2);
    EXPECT_EQ(ReadFile(straight / "energy.csv").substr(0, savedEnergy.size()), savedEnergy);

    // The saved directory is a run directory: nigori resume continues it.
    const Command resumed = RunNigori(
        {"resume", saved.string(), "--until", "0.06", "--threads", "1", "-q"}, "", dir.path);
    EXPECT_EQ(resumed.exitCode, 0) << resumed.output;
}

TEST_F(Shell, HelpExplainsEveryCommand) {
    const Command c = RunNigori({"shell", "--help"}, "", dir.path);
    EXPECT_EQ(c.exitCode, 0) << c.output;
    for (const char* usage :
         {"load SRC", "run DURATION", "step [N]", "status", "get [KEY", "set KEY VALUE",
          "probe X Y", "stats FIELD", "render FILE.png", "checkpoint [NAME]", "branch NAME",
          "branches", "switch NAME", "diff A B", "save DIR", "help [COMMAND]", "quit"})
        EXPECT_TRUE(Contains(c.output, usage)) << usage;
}

TEST(ShellCompletion, CommandsKeysAndFields) {
    using shell::CompletionCandidates;
    EXPECT_EQ(CompletionCandidates("", "swi"), std::vector<std::string>{"switch"});
    const auto keys = CompletionCandidates("get ", "time.c");
    EXPECT_NE(std::find(keys.begin(), keys.end(), "time.cfl"), keys.end());
    const auto assign = CompletionCandidates("branch b ", "time.cf");
    EXPECT_EQ(assign, std::vector<std::string>{"time.cfl="});
    const auto block = CompletionCandidates("set ", "probe[1].pos");
    EXPECT_EQ(block, std::vector<std::string>{"probe[1].position"});
    EXPECT_EQ(CompletionCandidates("stats ", "veloc"), std::vector<std::string>{"velocity"});
    EXPECT_TRUE(CompletionCandidates("load ", "cas").empty());  // file names
}

}  // namespace
}  // namespace nigori

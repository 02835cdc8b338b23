// Issue 15 item 1: a fresh run never removes an earlier run in its directory before it has a
// checkpoint of its own. Without --overwrite a directory holding a run is refused; with it the
// earlier files are kept aside and come back if the new run ends (or was killed) before its
// first checkpoint.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <thread>

#include "replay_test_support.h"
#include "run/run_directory.h"

namespace nigori {
namespace {

using replaytest::Contains;
using replaytest::ReadFile;
using replaytest::TempDir;
using replaytest::WriteFile;
namespace fs = std::filesystem;

/// Every file under dir (but the lock) with its contents, to see that nothing changed.
std::string Contents(const fs::path& dir) {
    std::string out;
    std::vector<fs::path> files;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file() && e.path().filename() != ".lock") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files)
        out += fs::relative(f, dir).string() + "\n" + ReadFile(f) + "\n";
    return out;
}

struct Finished {
    TempDir dir;
    fs::path casePath, out;
    std::string before;
};

/// A finished small dam-break run in dir/out.
void MakeFinishedRun(Finished& f) {
    f.casePath = f.dir / "dam.toml";
    WriteFile(f.casePath, replaytest::SmallDamBreakToml());
    f.out = f.dir / "out";
    const replaytest::Command c = replaytest::RunNigori(
        {"run", f.casePath.string(), "-o", f.out.string(), "--until", "0.03", "-q"},
        f.dir / "first.log");
    ASSERT_EQ(c.exitCode, 0) << c.output;
    ASSERT_FALSE(RunDirectory(f.out).ListCheckpoints().empty());
    f.before = Contents(f.out);
}

TEST(Overwrite, ARunIntoADirectoryHoldingARunIsRefusedWithoutOverwrite) {
    Finished f;
    MakeFinishedRun(f);
    const replaytest::Command c = replaytest::RunNigori(
        {"run", f.casePath.string(), "-o", f.out.string(), "--until", "0.02", "-q"}, f.dir / "log");
    EXPECT_EQ(c.exitCode, 1) << c.output;
    EXPECT_TRUE(Contains(c.output, "holds an earlier run; pass --overwrite")) << c.output;
    EXPECT_TRUE(Contains(c.output, "nigori resume")) << c.output;
    EXPECT_EQ(Contents(f.out), f.before);
}

TEST(Overwrite, ARunThatStopsAtStepZeroPutsTheEarlierRunBack) {
    Finished f;
    MakeFinishedRun(f);
    // A gravity no time step can follow: the run stops at step 0, before any checkpoint.
    const replaytest::Command c =
        replaytest::RunNigori({"run", f.casePath.string(), "-o", f.out.string(), "--overwrite",
                               "--set", "physics.gravity=[0,-1e30]", "-q"},
                              f.dir / "log");
    EXPECT_EQ(c.exitCode, 2) << c.output;
    EXPECT_TRUE(Contains(c.output, "stopped at step 0")) << c.output;
    EXPECT_TRUE(Contains(c.output, "the earlier run in")) << c.output;
    EXPECT_EQ(Contents(f.out), f.before);
    EXPECT_FALSE(fs::exists(RunDirectory(f.out).Replaced()));
}

TEST(Overwrite, ARunWithACheckpointReplacesTheEarlierRun) {
    Finished f;
    MakeFinishedRun(f);
    const replaytest::Command c =
        replaytest::RunNigori({"run", f.casePath.string(), "-o", f.out.string(), "--overwrite",
                               "--until", "0.05", "--set", "name=second"},
                              f.dir / "log");
    EXPECT_EQ(c.exitCode, 0) << c.output;
    EXPECT_TRUE(Contains(c.output, "the earlier run's files are removed")) << c.output;
    const RunDirectory dir(f.out);
    EXPECT_FALSE(fs::exists(dir.Replaced()));
    EXPECT_TRUE(Contains(ReadFile(dir.Resolved()), "name = \"second\""));
    // Only the new run's files: its checkpoints, and one run.log of its own.
    const auto ck = dir.ListCheckpoints();
    ASSERT_FALSE(ck.empty());
    EXPECT_TRUE(Contains(ReadFile(dir.Log()), "case 'second'"));
    EXPECT_FALSE(Contains(ReadFile(dir.Log()), "case 'small_dam'"));
}

TEST(Overwrite, AnOverwriteRunKilledBeforeItsFirstCheckpointLosesNothing) {
    Finished f;
    MakeFinishedRun(f);
    // A long run without a checkpoint for a while: killed while it steps.
    const pid_t pid = replaytest::StartNigori(
        {"run", f.casePath.string(), "-o", f.out.string(), "--overwrite", "--set",
         "output.checkpoint_every=100", "--set", "output.field_every=100", "--until", "1000",
         "--threads", "1", "-q"},
        f.dir / "killed.log");
    ASSERT_GT(pid, 0);
    const RunDirectory dir(f.out);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!Contains(ReadFile(dir.Log()), "simulating t = ") &&
           std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ASSERT_EQ(kill(pid, SIGKILL), 0);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(fs::is_directory(dir.Replaced()));
    EXPECT_EQ(Contents(dir.Replaced()), f.before);

    // Without --overwrite the directory is refused (the earlier run is in .replaced).
    const replaytest::Command refused = replaytest::RunNigori(
        {"run", f.casePath.string(), "-o", f.out.string(), "-q"}, f.dir / "refused.log");
    EXPECT_EQ(refused.exitCode, 1) << refused.output;
    // The next --overwrite run keeps .replaced as the earlier run; ending at step 0 it puts
    // that run back, whole.
    const replaytest::Command next =
        replaytest::RunNigori({"run", f.casePath.string(), "-o", f.out.string(), "--overwrite",
                               "--set", "physics.gravity=[0,-1e30]", "-q"},
                              f.dir / "next.log");
    EXPECT_EQ(next.exitCode, 2) << next.output;
    EXPECT_EQ(Contents(f.out), f.before);
    EXPECT_FALSE(fs::exists(dir.Replaced()));
}

}  // namespace
}  // namespace nigori

// Two nigori processes on one run directory: the second is refused and changes nothing; the
// lock of a process killed with SIGKILL is taken over by the next run, with a note.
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

/// The names of every file under dir with their sizes, to see that nothing changed.
std::string Listing(const fs::path& dir) {
    std::string out;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        if (!e.is_regular_file()) continue;
        out += fs::relative(e.path(), dir).string() + " " + std::to_string(e.file_size()) + "\n";
    }
    return out;
}

TEST(RunLock, ASecondRunOnABusyDirectoryIsRefusedAndAKilledHoldersLockTakenOver) {
    TempDir dir;
    const fs::path casePath = dir / "dam.toml";
    WriteFile(casePath, replaytest::SmallDamBreakToml());
    const fs::path out = dir / "out";
    // A run long enough to be busy while the second starts (killed below).
    const pid_t first = replaytest::StartNigori(
        {"run", casePath.string(), "-o", out.string(), "--until", "1000", "--threads", "1", "-q"},
        dir / "first.log");
    ASSERT_GT(first, 0);
    const fs::path lock = RunDirectoryLock::PathOf(RunDirectory(out));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (RunDirectory(out).ListCheckpoints().empty() &&
           std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_TRUE(Contains(ReadFile(lock), "pid " + std::to_string(first))) << ReadFile(lock);

    // The second run: refused before it touches anything (the first is stopped meanwhile, so
    // that the listing cannot move under the comparison).
    ASSERT_EQ(kill(first, SIGSTOP), 0);
    int stopped = 0;
    ASSERT_EQ(waitpid(first, &stopped, WUNTRACED), first);  // until it has stopped
    ASSERT_TRUE(WIFSTOPPED(stopped));
    const std::string before = Listing(out);
    const replaytest::Command second = replaytest::RunNigori(
        {"run", casePath.string(), "-o", out.string(), "--until", "0.01", "--threads", "1", "-q"},
        dir / "second.log");
    EXPECT_EQ(second.exitCode, 1);
    EXPECT_TRUE(
        Contains(second.output, "is in use by another nigori (pid " + std::to_string(first)))
        << second.output;
    EXPECT_EQ(Listing(out), before);
    const replaytest::Command resume =
        replaytest::RunNigori({"resume", out.string(), "-q"}, dir / "resume.log");
    EXPECT_EQ(resume.exitCode, 1);
    EXPECT_TRUE(Contains(resume.output, "is in use")) << resume.output;

    // kill -9 leaves the lock file with the holder's line; the next run takes it over.
    ASSERT_EQ(kill(first, SIGKILL), 0);
    int status = 0;
    waitpid(first, &status, 0);
    const replaytest::Command third =
        replaytest::RunNigori({"run", casePath.string(), "-o", out.string(), "--until", "0.01",
                               "--threads", "1", "--overwrite"},
                              dir / "third.log");
    EXPECT_EQ(third.exitCode, 0) << third.output;
    EXPECT_TRUE(Contains(third.output, "was left by a process that ended")) << third.output;
    EXPECT_TRUE(Contains(ReadFile(out / "run.log"), "taken over"));
    EXPECT_EQ(ReadFile(lock), "");  // released in order
}

}  // namespace
}  // namespace nigori

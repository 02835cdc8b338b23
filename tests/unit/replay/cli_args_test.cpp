// Arguments of the run commands that must be refused before anything is written.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <cstdlib>

#include "replay_test_support.h"

namespace nigori {
namespace {

using replaytest::Contains;
using replaytest::TempDir;
using replaytest::WriteFile;
namespace fs = std::filesystem;

/// dir/dam.toml: the small dam break of replay_test_support.h, written once per test.
fs::path SmallDamCase(const TempDir& dir) {
    const fs::path casePath = dir / "dam.toml";
    WriteFile(casePath, replaytest::SmallDamBreakToml());
    return casePath;
}

/// A finished run of it to t = 0.05 s in dir/run.
fs::path FinishedSmallRun(const TempDir& dir) {
    const fs::path run = dir / "run";
    const replaytest::Command c = replaytest::RunNigori(
        {"run", SmallDamCase(dir).string(), "-o", run.string(), "--until", "0.05", "-q"},
        dir / "log");
    EXPECT_EQ(c.exitCode, 0) << c.output;
    return run;
}

TEST(CliArgs, UntilMustBeAFiniteTime) {
    TempDir dir;
    const fs::path casePath = SmallDamCase(dir);
    for (const std::string bad : {"nan", "inf", "-1", "0.1s", "x"}) {
        const fs::path out = dir / ("out_" + std::to_string(bad.size()) + bad.substr(0, 1));
        const replaytest::Command c = replaytest::RunNigori(
            {"run", casePath.string(), "-o", out.string(), "--until", bad, "-q"}, dir / "log");
        EXPECT_NE(c.exitCode, 0) << bad;
        EXPECT_TRUE(Contains(c.output, "--until")) << c.output;
        EXPECT_FALSE(fs::exists(out)) << bad;  // refused before OUT is made
    }
    const replaytest::Command branch = replaytest::RunNigori(
        {"branch", (dir / "none.ckpt").string(), "-o", (dir / "b").string(), "--until", "nan"},
        dir / "log");
    EXPECT_NE(branch.exitCode, 0);
    EXPECT_TRUE(Contains(branch.output, "finite time")) << branch.output;
    const replaytest::Command resume =
        replaytest::RunNigori({"resume", dir.path.string(), "--until", "nan"}, dir / "log");
    EXPECT_NE(resume.exitCode, 0);
    EXPECT_TRUE(Contains(resume.output, "finite time")) << resume.output;
}

// Issue 15 item 9: --threads 100000 (or OMP_NUM_THREADS=100000) crashed in libgomp.
TEST(CliArgs, ThreadCountIsLimited) {
    TempDir dir;
    const fs::path casePath = SmallDamCase(dir);
    const replaytest::Command many = replaytest::RunNigori(
        {"run", casePath.string(), "-o", (dir / "many").string(), "--threads", "100000", "-q"},
        dir / "log");
    EXPECT_NE(many.exitCode, 0);
    EXPECT_TRUE(Contains(many.output, "four per core")) << many.output;
    EXPECT_FALSE(fs::exists(dir / "many"));
    ::setenv("OMP_NUM_THREADS", "100000", 1);
    const replaytest::Command env = replaytest::RunNigori(
        {"run", casePath.string(), "-o", (dir / "env").string(), "--until", "0.01", "-q"},
        dir / "log");
    ::unsetenv("OMP_NUM_THREADS");
    EXPECT_EQ(env.exitCode, 0) << env.output;
    EXPECT_TRUE(Contains(env.output, "OMP_NUM_THREADS")) << env.output;
}

// Issue 15 item 2: output intervals below time.min_dt looped forever; so did render --every
// 1e-12.
TEST(CliArgs, TinyOutputIntervalsAreRefused) {
    TempDir dir;
    const fs::path casePath = SmallDamCase(dir);
    for (const std::string set :
         {"output.diagnostics_every=1e-320", "output.checkpoint_every=5e-324",
          "output.field_every=1e-15", "output.frame_every=1e-300"}) {
        const fs::path out = dir / "tiny";
        const replaytest::Command c = replaytest::RunNigori(
            {"run", casePath.string(), "-o", out.string(), "--set", set, "-q"}, dir / "log");
        EXPECT_NE(c.exitCode, 0) << set;
        EXPECT_TRUE(Contains(c.output, set.substr(0, set.find('=')))) << c.output;
        EXPECT_TRUE(Contains(c.output, "time.min_dt")) << c.output;
        EXPECT_FALSE(fs::exists(out)) << set;
    }
    const fs::path run = FinishedSmallRun(dir);
    const replaytest::Command render = replaytest::RunNigori(
        {"render", run.string(), "-o", (dir / "frames").string(), "--every", "1e-12"}, dir / "log");
    EXPECT_NE(render.exitCode, 0);
    EXPECT_TRUE(Contains(render.output, "--every")) << render.output;
}

// Issue 15 item 8: a case too big for the machine ended in a bare std::bad_alloc; a box 2^31
// spacings tall overflowed into an empty block and ran with 0 fluid.
TEST(CliArgs, ACaseTooBigForTheMachineIsRefusedBeforeAllocating) {
    TempDir dir;
    const fs::path casePath = SmallDamCase(dir);
    for (const std::string set :
         {"particles.spacing=1e-7", "fluid.0.box=[0.0, 0.0, 0.5, 2147483648.0]"}) {
        const fs::path out = dir / "big";
        const replaytest::Command c = replaytest::RunNigori(
            {"run", casePath.string(), "-o", out.string(), "--set", set, "-q"}, dir / "log");
        EXPECT_EQ(c.exitCode, 1) << set;
        EXPECT_TRUE(Contains(c.output, "particles.spacing")) << c.output;
        EXPECT_TRUE(Contains(c.output, "fluid[0].box")) << c.output;
        EXPECT_FALSE(fs::exists(out)) << set;
    }
}

// Issue 15, the case-file fuzzer's memory limit: the particle budget counted the machine's
// memory only, so under `ulimit -v` a case that fits the machine but not the limit got as far
// as allocating and ended in "std::bad_alloc". It is refused up front, naming the file and key.
TEST(CliArgs, TheParticleBudgetHoldsUnderAnAddressSpaceLimit) {
    TempDir dir;
    const fs::path casePath = SmallDamCase(dir);
    const fs::path out = dir / "big";
    // 0.146 x 0.292 m at 1.5e-4 m: about 1.9 million particles, some 4 GB by the estimate.
    const fs::path log = dir / "log";
    const pid_t pid = ::fork();
    if (pid == 0) {
        const rlimit limit{2000000000, 2000000000};  // B, as ulimit -v 2000000 nearly
        ::setrlimit(RLIMIT_AS, &limit);
        const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(fd, 1);
        ::dup2(fd, 2);
        ::execl(replaytest::NigoriPath().c_str(), "nigori", "run", casePath.c_str(), "-o",
                out.c_str(), "--set", "particles.spacing=1.5e-4", "--threads", "1", "-q",
                static_cast<char*>(nullptr));
        ::_exit(127);
    }
    const replaytest::Command c = replaytest::WaitNigori(pid, log);
    EXPECT_EQ(c.exitCode, 1) << c.output;
    EXPECT_FALSE(Contains(c.output, "bad_alloc")) << c.output;
    EXPECT_TRUE(Contains(c.output, "error: " + casePath.string() + ": fluid[0].box: ")) << c.output;
    EXPECT_TRUE(Contains(c.output, "ulimit -v")) << c.output;
    EXPECT_FALSE(fs::exists(out));
}

// Issue 15 item 13: a FIFO given as a checkpoint blocked inspect and branch forever.
TEST(CliArgs, AFifoIsNotACheckpoint) {
    TempDir dir;
    const fs::path fifo = dir / "checkpoint_0000000001.ckpt";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    const replaytest::Command inspect =
        replaytest::RunNigori({"inspect", fifo.string()}, dir / "log");
    EXPECT_NE(inspect.exitCode, 0);
    EXPECT_TRUE(Contains(inspect.output, "not a regular file")) << inspect.output;
    const replaytest::Command branch = replaytest::RunNigori(
        {"branch", fifo.string(), "-o", (dir / "b").string(), "-q"}, dir / "log");
    EXPECT_NE(branch.exitCode, 0);
    EXPECT_TRUE(Contains(branch.output, "not a regular file")) << branch.output;
    EXPECT_FALSE(fs::exists(dir / "b"));
}

// Issue 15 item 13: render --quiet hid the warning that a time asked for has no snapshot,
// against its help ("Print only warnings and errors").
TEST(CliArgs, RenderQuietKeepsWarnings) {
    TempDir dir;
    const fs::path run = FinishedSmallRun(dir);
    const replaytest::Command render = replaytest::RunNigori(
        {"render", run.string(), "-o", (dir / "frames").string(), "--times", "0.2", "-q"},
        dir / "log");
    EXPECT_EQ(render.exitCode, 0) << render.output;
    EXPECT_TRUE(Contains(render.output, "warning: no snapshot at t = 0.2")) << render.output;
}

// Issue 15 item 13: a run that stops names the particle that stopped it.
TEST(CliArgs, AStoppedRunNamesTheParticle) {
    TempDir dir;
    const fs::path casePath = SmallDamCase(dir);
    // A smallest step the surge soon needs to go below: the time step collapses.
    const replaytest::Command c =
        replaytest::RunNigori({"run", casePath.string(), "-o", (dir / "out").string(), "--set",
                               "time.max_dt=0.01", "--set", "time.min_dt=0.003", "-q"},
                              dir / "log");
    EXPECT_EQ(c.exitCode, 2) << c.output;
    EXPECT_TRUE(Contains(c.output, "the fastest particle: id ")) << c.output;
    EXPECT_TRUE(Contains(c.output, "(fluid block 'fluid0') at (")) << c.output;
}

}  // namespace
}  // namespace nigori

// Arguments of the run commands that must be refused before anything is written.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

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

/// Runs bin/nigori under an address-space limit (B), as `ulimit -v` does.
replaytest::Command RunNigoriLimited(const std::vector<std::string>& args, const fs::path& log,
                                     rlim_t bytes) {
    std::vector<std::string> all = {replaytest::NigoriPath()};
    all.insert(all.end(), args.begin(), args.end());
    const pid_t pid = fork();
    if (pid == 0) {
        const rlimit lim{bytes, bytes};
        setrlimit(RLIMIT_AS, &lim);
        const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(fd, 1);
        dup2(fd, 2);
        std::vector<char*> argv;
        for (std::string& a : all) argv.push_back(a.data());
        argv.push_back(nullptr);
        execv(argv[0], argv.data());
        _exit(127);
    }
    return replaytest::WaitNigori(pid, log);
}

/// `nigori run CASE -o OUT --set SET... --until 0.01 --threads 1 -q` under an address-space
/// limit of 2 GB.
replaytest::Command RunUnder2GB(const fs::path& casePath, const fs::path& out,
                                const std::vector<std::string>& sets, const fs::path& log) {
    std::vector<std::string> args = {"run",  casePath.string(), "-o", out.string(), "--until",
                                     "0.01", "--threads",       "1",  "-q"};
    for (const std::string& set : sets) {
        args.push_back("--set");
        args.push_back(set);
    }
    return RunNigoriLimited(args, log, 2000000000);  // B, about ulimit -v 2000000
}

// Issue 15, found by the case-file fuzzer under its memory limit: the particle budget counted
// the machine's memory only, so under `ulimit -v` a case that fits the machine but not the
// limit got as far as allocating and ended in "std::bad_alloc"; and the neighbour grid, dense
// over the domain, was not counted at all (a wall point 300 m up in the dam break made a
// domain of 61 m x 660 m: 5e8 cells, 8 GB, for 250 000 particles). Both are refused up front,
// naming file and key.
TEST(CliArgs, TheMemoryBudgetHoldsUnderAnAddressSpaceLimit) {
    TempDir dir;
    const fs::path casePath = SmallDamCase(dir);
    const fs::path out = dir / "big";
    const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
        // 0.146 x 0.292 m at 1.5e-4 m: about 1.9 million particles, some 4 GB.
        {{"particles.spacing=1.5e-4"}, "fluid[0].box"},
        // A wall point 100 km up: the automatic domain follows it.
        {{"wall.0.points=[[0.0, 1e5], [0.0, 0.0], [0.584, 0.0], [0.584, 0.584]]"},
         "wall[0].points"}};
    for (const auto& [sets, key] : cases) {
        const replaytest::Command c = RunUnder2GB(casePath, out, sets, dir / "log");
        EXPECT_EQ(c.exitCode, 1) << c.output;
        EXPECT_FALSE(Contains(c.output, "bad_alloc")) << c.output;
        EXPECT_TRUE(Contains(c.output, "error: " + casePath.string() + ": " + key + ": "))
            << c.output;
        EXPECT_TRUE(Contains(c.output, "ulimit -v")) << c.output;
        EXPECT_FALSE(fs::exists(out));
    }
    // 576 particles in a domain 2 km wide (3e9 cells of 0.035 m, some 50 GB, for a grid dense
    // over the domain): the grid is clipped to the particles (NeighbourGrid::MaxCells), so
    // the run fits.
    const replaytest::Command wide = RunUnder2GB(
        casePath, out, {"domain.lower=[-1000.0, -1000.0]", "domain.upper=[1000.0, 1000.0]"},
        dir / "log");
    EXPECT_EQ(wide.exitCode, 0) << wide.output;
}

// --max-steps N stops a run after N steps with the usual last outputs; the case-file fuzzer
// bounds the work of its mutants with it (an output interval of 1e-7 s is valid and asks for
// 100 000 steps to t = 0.01 s).
TEST(CliArgs, MaxStepsBoundsARun) {
    TempDir dir;
    const fs::path casePath = SmallDamCase(dir);
    const fs::path out = dir / "few";
    const replaytest::Command c = replaytest::RunNigori(
        {"run", casePath.string(), "-o", out.string(), "--set", "output.diagnostics_every=1e-7",
         "--max-steps", "3", "--threads", "1"},
        dir / "log");
    EXPECT_EQ(c.exitCode, 0) << c.output;
    EXPECT_TRUE(Contains(c.output, "3 steps")) << c.output;
    EXPECT_TRUE(fs::exists(out / "checkpoints" / "checkpoint_0000000003.ckpt"));
    const replaytest::Command bad = replaytest::RunNigori(
        {"run", casePath.string(), "-o", (dir / "bad").string(), "--max-steps", "-1"}, dir / "log");
    EXPECT_NE(bad.exitCode, 0);
    EXPECT_TRUE(Contains(bad.output, "--max-steps")) << bad.output;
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

// Issue 15 item 13: --size 16384x16384 passed the option checks, then failed in OSMesa ("no
// float framebuffer"). The checks are the real limit now, and say the largest size; so does
// output.frame_size.
TEST(CliArgs, RenderSizeOverTheLargestFrameIsRefused) {
    TempDir dir;
    const fs::path run = FinishedSmallRun(dir);
    for (const std::string size : {"16384x16384", "16384x8193", "12000x12000"}) {
        const replaytest::Command render =
            replaytest::RunNigori({"render", run.string(), "-o", (dir / "big.png").string(),
                                   "--times", "0.05", "--size", size, "-q"},
                                  dir / "log");
        EXPECT_EQ(render.exitCode, 1) << size << "\n" << render.output;
        EXPECT_TRUE(Contains(render.output, "got '" + size + "'")) << render.output;
        EXPECT_TRUE(Contains(render.output, "16384x8192")) << render.output;
        EXPECT_FALSE(fs::exists(dir / "big.png")) << size;
    }
    const replaytest::Command c = replaytest::RunNigori(
        {"run", SmallDamCase(dir).string(), "-o", (dir / "frames_run").string(), "--until", "0.01",
         "--set", "output.frame_every=0.01", "--set", "output.frame_size=16384x16384", "-q"},
        dir / "log");
    EXPECT_EQ(c.exitCode, 1) << c.output;
    EXPECT_TRUE(Contains(c.output, "output.frame_size")) << c.output;
    EXPECT_TRUE(Contains(c.output, "16384x8192")) << c.output;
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

// Issue 15 item 8: --max-memory refuses a case over it before anything is allocated, naming
// the key that drives it; a size that is not one is a usage error.
TEST(CliArgs, MaxMemoryRefusesACaseOverIt) {
    TempDir dir;
    const fs::path casePath = SmallDamCase(dir);
    const fs::path out = dir / "out";
    const replaytest::Command c = replaytest::RunNigori(
        {"run", casePath.string(), "-o", out.string(), "--max-memory", "100k", "-q"}, dir / "log");
    EXPECT_EQ(c.exitCode, 1) << c.output;
    EXPECT_TRUE(Contains(c.output, "free under --max-memory")) << c.output;
    EXPECT_TRUE(Contains(c.output, "wall[0].points")) << c.output;  // the largest part
    EXPECT_FALSE(fs::exists(out));
    const replaytest::Command bad = replaytest::RunNigori(
        {"run", casePath.string(), "-o", out.string(), "--max-memory", "lots"}, dir / "log");
    EXPECT_NE(bad.exitCode, 0);
    EXPECT_TRUE(Contains(bad.output, "not a memory size: lots")) << bad.output;
    const replaytest::Command fits =
        replaytest::RunNigori({"run", casePath.string(), "-o", out.string(), "--max-memory", "1G",
                               "--until", "0.01", "-q"},
                              dir / "log");
    EXPECT_EQ(fits.exitCode, 0) << fits.output;
}

// Issue 15 item 6: running out of memory during a step aborted inside OpenMP (exit 134, an
// empty run.log). Over a sweep of address-space limits every run now ends as a refusal, a
// message naming what ran out, or a finished run; never a signal.
TEST(CliArgs, OutOfMemoryAtAnyLimitEndsAsAMessage) {
    TempDir dir;
    const std::string casePath = std::string(NIGORI_SOURCE_DIR) + "/cases/dambreak_ko1996.toml";
    int refused = 0, outOfMemory = 0, finished = 0;
    for (rlim_t mb = 260; mb <= 620; mb += 20) {
        SCOPED_TRACE("ulimit -v " + std::to_string(mb * 1024));
        const fs::path out = dir / ("out_" + std::to_string(mb));
        const replaytest::Command c = RunNigoriLimited(
            {"run", casePath, "-o", out.string(), "--set", "particles.spacing=0.001", "--until",
             "0.004", "--threads", "2", "-q"},
            dir / "log", mb << 20);
        ASSERT_TRUE(c.exitCode == 0 || c.exitCode == 1) << c.exitCode << "\n" << c.output;
        if (c.exitCode == 0) {
            ++finished;
        } else if (Contains(c.output, "would make about") ||
                   Contains(c.output, "would need a neighbour grid")) {
            ++refused;
        } else {
            EXPECT_TRUE(Contains(c.output, "out of memory") || Contains(c.output, "cannot"))
                << c.output;
            ++outOfMemory;
            if (fs::exists(out / "run.log"))
                EXPECT_TRUE(Contains(replaytest::ReadFile(out / "run.log"), "out of memory"));
        }
        fs::remove_all(out);
    }
    std::cout << "[ memory sweep ] " << refused << " refused, " << outOfMemory << " out of memory, "
              << finished << " finished\n";
    EXPECT_GT(finished, 0);
    EXPECT_GT(refused + outOfMemory, 0);
}
// Found by the case-file fuzzer (mutants 8175 and 6122 of its seed): a grain of 1e308 m, or a
// viscosity of 5e-324 m^2/s, made the state NaN, and the multigrid setup of the NaN pressure
// system grew without bound (12 GB). The step now stops as non-finite, in bounded memory.
TEST(CliArgs, ANonFinitePressureSystemStopsTheRunInBoundedMemory) {
    TempDir dir;
    const std::string casePath = std::string(NIGORI_SOURCE_DIR) + "/cases/mcleod1999.toml";
    for (const std::string set : {"sediment.d50=1e308", "water.viscosity=5e-324"}) {
        SCOPED_TRACE(set);
        const fs::path out = dir / ("out_" + std::to_string(set.size()));
        const replaytest::Command c =
            RunNigoriLimited({"run", casePath, "-o", out.string(), "--set", set, "--until", "0.01",
                              "--max-steps", "20", "--threads", "1", "-q"},
                             dir / "log", rlim_t(1) << 30);
        EXPECT_EQ(c.exitCode, 2) << c.output;
        EXPECT_TRUE(Contains(c.output, "became non-finite")) << c.output;
        EXPECT_FALSE(Contains(c.output, "out of memory")) << c.output;
    }
}

}  // namespace
}  // namespace nigori

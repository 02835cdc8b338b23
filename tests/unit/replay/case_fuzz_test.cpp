// Issue 15: the case-file fuzzer, 500 mutants of the shipped cases (tests/slow has 10 000).
// Each runs bin/nigori in a child process under a 1 GiB address-space limit and a 20 s wall
// limit; none may crash, hang or allocate beyond the limit, and every refusal names the file
// and the line or key (support/case_fuzzer.h).
#include <gtest/gtest.h>

#include <cstring>
#include <iostream>

#include "replay_test_support.h"
#include "tests/support/case_fuzzer.h"
#include "tests/support/checkpoint_fuzzer.h"

namespace nigori {
namespace {

using replaytest::TempDir;
namespace fs = std::filesystem;

constexpr std::uint64_t FuzzSeed = 20261217;

fuzz::CaseMutator ShippedMutator() {
    return fuzz::CaseMutator(fuzz::ShippedCases(fs::path(NIGORI_SOURCE_DIR) / "cases"), CaseKeys());
}

TEST(CaseFuzz, MutantsAreReproducible) {
    const fuzz::CaseMutator mutator = ShippedMutator();
    for (std::uint64_t i = 0; i < 50; ++i) {
        const fuzz::Mutant a = mutator.Make(FuzzSeed, i);
        const fuzz::Mutant b = mutator.Make(FuzzSeed, i);
        EXPECT_EQ(a.text, b.text) << i;
        EXPECT_EQ(a.description, b.description) << i;
    }
    // Different mutants differ, and differ from every shipped case.
    EXPECT_NE(mutator.Make(FuzzSeed, 0).text, mutator.Make(FuzzSeed, 1).text);
    EXPECT_NE(mutator.Make(FuzzSeed, 0).text, mutator.Make(FuzzSeed + 1, 0).text);
}

TEST(CaseFuzz, LocatedMessages) {
    const std::string p = "/tmp/m.toml";
    EXPECT_TRUE(fuzz::Located("error: /tmp/m.toml:3:7: time.end: must be > 0\n", p));
    EXPECT_TRUE(fuzz::Located("error: /tmp/m.toml:3:7: TOML syntax error: x\n", p));
    EXPECT_TRUE(fuzz::Located("error: /tmp/m.toml: particles.spacing: is required\n", p));
    EXPECT_TRUE(fuzz::Located("warning: w\nerror: /tmp/m.toml: fluid[0].box: too big\n", p));
    EXPECT_FALSE(fuzz::Located("error: std::bad_alloc\n", p));
    EXPECT_FALSE(fuzz::Located("error: case 'x': something\n", p));
    EXPECT_FALSE(fuzz::Located("error: /tmp/m.toml: something went wrong\n", p));
    EXPECT_FALSE(fuzz::Located("no error line at all /tmp/m.toml:3:7\n", p));
}

using replaytest::SmallHydrostaticRun;
constexpr const char* NewestCheckpoint = replaytest::SmallRunNewestCheckpoint;

/// The last checkpoint of SmallHydrostaticRun.
std::string SmallCheckpoint(const TempDir& dir) {
    return replaytest::ReadFile(SmallHydrostaticRun(dir) / "checkpoints" / NewestCheckpoint);
}

TEST(CheckpointFuzz, FittedMutantsPassTheChecksum) {
    TempDir dir;
    const std::string base = SmallCheckpoint(dir);
    ASSERT_GT(base.size(), 80u);
    // Fitting an unchanged file changes nothing: the fit is the writer's own layout.
    std::string same = base;
    fuzz::CheckpointMutator::FitLengthAndChecksum(same);
    EXPECT_EQ(same, base);
    const fuzz::CheckpointMutator mutator(base, CaseKeys());
    std::size_t fitted = 0;
    for (std::uint64_t i = 0; i < 40; ++i) {
        const fuzz::Mutant m = mutator.Make(FuzzSeed, i);
        EXPECT_EQ(m.text, mutator.Make(FuzzSeed, i).text) << i;
        if (!replaytest::Contains(m.description, "checksum fitted")) continue;
        ++fitted;
        const fs::path p = dir / "m.ckpt";
        replaytest::WriteFile(p, m.text);
        const CheckpointSummary s = InspectCheckpointFile(p.string());
        EXPECT_FALSE(replaytest::Contains(s.problem, "checksum")) << i << ": " << s.problem;
    }
    EXPECT_GT(fitted, 20u);
}

// Found by the checkpoint fuzzer: a checkpoint whose case is beyond the particle budget (here
// spacing = 1e-9 m, length and checksum fitted) was refused by branch without naming the file.
TEST(CheckpointFuzz, ABranchBeyondTheBudgetNamesTheCheckpoint) {
    TempDir dir;
    std::string bytes = SmallCheckpoint(dir);
    const std::string from = "spacing = 0.02", to = "spacing = 1e-9";
    const auto at = bytes.find(from);
    ASSERT_NE(at, std::string::npos);
    bytes.replace(at, from.size(), to);
    // The case text's u64 length opens the payload.
    const std::size_t lengthAt = checkpointformat::HeaderBytes;
    std::uint64_t length = 0;
    std::memcpy(&length, bytes.data() + lengthAt, 8);
    length += to.size() - from.size();
    std::memcpy(bytes.data() + lengthAt, &length, 8);
    fuzz::CheckpointMutator::FitLengthAndChecksum(bytes);
    const fs::path ckpt = dir / "huge_case.ckpt";
    replaytest::WriteFile(ckpt, bytes);
    const replaytest::Command c = replaytest::RunNigori(
        {"branch", ckpt.string(), "-o", (dir / "b").string(), "-q"}, dir / "log");
    EXPECT_EQ(c.exitCode, 1) << c.output;
    EXPECT_TRUE(replaytest::Contains(c.output, "error: " + ckpt.string() + ": ")) << c.output;
    EXPECT_TRUE(replaytest::Contains(c.output, "particles")) << c.output;
    EXPECT_FALSE(fs::exists(dir / "b"));
}

// The verdicts of the fuzzer, with a script in place of bin/nigori whose end is known.
TEST(CaseFuzz, JudgesCrashesHangsAndRefusals) {
    TempDir dir;
    const fuzz::CaseMutator mutator = ShippedMutator();
    const auto run = [&](const std::string& script) {
        const fs::path sh = dir / "fake.sh";
        replaytest::WriteFile(sh, "#!/bin/sh\n" + script + "\n");
        fs::permissions(sh, fs::perms::owner_all);
        fuzz::RunLimits limits;
        limits.wallSeconds = 1;
        const fuzz::FuzzSummary s = fuzz::RunCaseFuzz(mutator, FuzzSeed, 7, 1, 1, sh.string(),
                                                      dir.path, dir / "kept", limits);
        EXPECT_EQ(s.tried, 1u);
        for (std::size_t v = 0; v < s.counts.size(); ++v) {
            if (s.counts[v] == 1) return static_cast<fuzz::Verdict>(v);
        }
        ADD_FAILURE() << s.Table();
        return fuzz::Verdict::Ran;
    };
    EXPECT_EQ(run("exit 0"), fuzz::Verdict::Ran);
    EXPECT_EQ(run("exit 2"), fuzz::Verdict::Stopped);
    EXPECT_EQ(run("echo \"error: $2:4:1: time.end: must be > 0\"; exit 1"), fuzz::Verdict::Refused);
    EXPECT_EQ(run("echo 'error: somewhere'; exit 1"), fuzz::Verdict::Unlocated);
    EXPECT_EQ(run("echo 'error: std::bad_alloc'; exit 1"), fuzz::Verdict::OverMemory);
    EXPECT_EQ(run("kill -SEGV $$"), fuzz::Verdict::Crashed);
    EXPECT_EQ(run("exit 134"), fuzz::Verdict::Crashed);
    EXPECT_EQ(run("sleep 30"), fuzz::Verdict::Hung);
    // The address-space limit holds in the child: a 3000 MB buffer does not fit under 1 GiB.
    EXPECT_EQ(run("dd if=/dev/zero of=/dev/null bs=3000M count=1 2>/dev/null && exit 0; "
                  "echo 'error: Cannot allocate memory'; exit 1"),
              fuzz::Verdict::OverMemory);
}

TEST(CaseFuzz, FiveHundredMutantsNeitherCrashNorHang) {
    TempDir dir;
    const fuzz::CaseMutator mutator = ShippedMutator();
    const fuzz::FuzzSummary s =
        fuzz::RunCaseFuzz(mutator, FuzzSeed, 0, 500, 2, replaytest::NigoriPath(), dir.path,
                          fs::path(NIGORI_BINARY_DIR) / "fuzz_failures");
    std::cout << "case-file mutants (seed " << FuzzSeed << ", 0..499): " << s.Table() << "\n";
    EXPECT_EQ(s.tried, 500u);
    for (const fuzz::FuzzFailure& f : s.failures) ADD_FAILURE() << fuzz::Describe(f, FuzzSeed);
    // The mutants reach every verdict that is allowed: they are not all refused at the parser.
    EXPECT_GT(s.Count(fuzz::Verdict::Ran), 25u) << s.Table();
    EXPECT_GT(s.Count(fuzz::Verdict::Refused), 100u) << s.Table();
}

// 60 checkpoint mutants, each given to inspect, branch and resume (tests/slow has 2000).
TEST(CheckpointFuzz, SixtyMutantsNeitherCrashNorHang) {
    TempDir dir;
    const fs::path run = SmallHydrostaticRun(dir);
    ASSERT_TRUE(fs::exists(run / "checkpoints" / NewestCheckpoint));
    const fuzz::CheckpointMutator mutator(
        replaytest::ReadFile(run / "checkpoints" / NewestCheckpoint), CaseKeys());
    const fs::path work = dir / "work";
    fs::create_directories(work);
    const fuzz::FuzzSummary s = fuzz::RunCheckpointFuzz(
        mutator, FuzzSeed, 0, 180, 2, replaytest::NigoriPath(), "0.03", run, NewestCheckpoint, work,
        fs::path(NIGORI_BINARY_DIR) / "fuzz_failures");
    std::cout << "checkpoint mutants (seed " << FuzzSeed
              << ", 0..59, inspect, branch and resume): " << s.Table() << "\n";
    EXPECT_EQ(s.tried, 180u);
    for (const fuzz::FuzzFailure& f : s.failures) ADD_FAILURE() << fuzz::Describe(f, FuzzSeed);
    EXPECT_GT(s.Count(fuzz::Verdict::Ran), 30u) << s.Table();
    EXPECT_GT(s.Count(fuzz::Verdict::Refused), 50u) << s.Table();
}

}  // namespace
}  // namespace nigori

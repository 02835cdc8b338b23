// Issue 15: the case-file fuzzer, 500 mutants of the shipped cases (tests/slow has 10 000).
// Each runs bin/nigori in a child process under a 2 GiB address-space limit and a 20 s wall
// limit; none may crash, hang or allocate beyond the limit, and every refusal names the file
// and the line or key (support/case_fuzzer.h).
#include <gtest/gtest.h>

#include <iostream>

#include "replay_test_support.h"
#include "tests/support/case_fuzzer.h"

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
    // The address-space limit holds in the child: a 3000 MB buffer does not fit under 2 GiB.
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

}  // namespace
}  // namespace nigori

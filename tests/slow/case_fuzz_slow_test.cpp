// Issue 15: the case-file fuzzer over 10 000 mutants of the shipped cases (the default suite
// runs the first 500, tests/unit/replay/case_fuzz_test.cpp), in 10 shards of 1000 so each
// stays inside ctest's time limit, and the checkpoint fuzzer over 2000 mutants (the default
// suite runs 60), each given to inspect, branch and resume, in 4 shards. Some minutes per
// shard on 2 cores.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iostream>

#include "tests/support/case_fuzzer.h"
#include "tests/support/checkpoint_fuzzer.h"
#include "tests/unit/replay/replay_test_support.h"

namespace nigori {
namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t FuzzSeed = 20261217;  // the seed of the default suite's 500
constexpr std::uint64_t ShardSize = 1000;

class CaseFuzzShard : public ::testing::TestWithParam<int> {};

TEST_P(CaseFuzzShard, NoMutantCrashesOrHangs) {
    const std::uint64_t first = static_cast<std::uint64_t>(GetParam()) * ShardSize;
    const fs::path work =
        fs::temp_directory_path() /
        ("nigori_case_fuzz_" + std::to_string(GetParam()) + "_" + std::to_string(::getpid()));
    fs::remove_all(work);
    fs::create_directories(work);
    const fuzz::CaseMutator mutator(fuzz::ShippedCases(fs::path(NIGORI_SOURCE_DIR) / "cases"),
                                    CaseKeys());
    const fuzz::FuzzSummary s = fuzz::RunCaseFuzz(
        mutator, FuzzSeed, first, ShardSize, 2, std::string(NIGORI_BINARY_DIR) + "/bin/nigori",
        work, fs::path(NIGORI_BINARY_DIR) / "fuzz_failures");
    fs::remove_all(work);
    std::cout << "case-file mutants (seed " << FuzzSeed << ", " << first << ".."
              << first + ShardSize - 1 << "): " << s.Table() << "\n";
    EXPECT_EQ(s.tried, ShardSize);
    for (const fuzz::FuzzFailure& f : s.failures) ADD_FAILURE() << fuzz::Describe(f, FuzzSeed);
}

INSTANTIATE_TEST_SUITE_P(TenThousand, CaseFuzzShard, ::testing::Range(0, 10));

class CheckpointFuzzShard : public ::testing::TestWithParam<int> {};

constexpr std::uint64_t CheckpointShardMutants = 500;

TEST_P(CheckpointFuzzShard, NoMutantCrashesOrHangs) {
    replaytest::TempDir dir;
    const fs::path run = replaytest::SmallHydrostaticRun(dir);
    const std::string newest = replaytest::SmallRunNewestCheckpoint;
    ASSERT_TRUE(fs::exists(run / "checkpoints" / newest));
    const fuzz::CheckpointMutator mutator(replaytest::ReadFile(run / "checkpoints" / newest),
                                          CaseKeys());
    const fs::path work = dir / "work";
    fs::create_directories(work);
    const std::uint64_t jobs = 3 * CheckpointShardMutants;
    const std::uint64_t first = static_cast<std::uint64_t>(GetParam()) * jobs;
    const fuzz::FuzzSummary s =
        fuzz::RunCheckpointFuzz(mutator, FuzzSeed, first, jobs, 2, replaytest::NigoriPath(), "0.03",
                                run, newest, work, fs::path(NIGORI_BINARY_DIR) / "fuzz_failures");
    std::cout << "checkpoint mutants (seed " << FuzzSeed << ", " << first / 3 << ".."
              << (first + jobs) / 3 - 1 << ", inspect, branch and resume): " << s.Table() << "\n";
    EXPECT_EQ(s.tried, jobs);
    for (const fuzz::FuzzFailure& f : s.failures) ADD_FAILURE() << fuzz::Describe(f, FuzzSeed);
}

INSTANTIATE_TEST_SUITE_P(TwoThousand, CheckpointFuzzShard, ::testing::Range(0, 4));

}  // namespace
}  // namespace nigori

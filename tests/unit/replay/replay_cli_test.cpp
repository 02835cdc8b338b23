// Run, resume, branch, inspect and lineage through the run driver (in process) and through the
// nigori executable: exact continuation, fallback past a damaged checkpoint, refusals that
// change nothing, SIGTERM.
#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>
#include <thread>

#include "case/case_loader.h"
#include "io/lineage.h"
#include "replay/checkpoint.h"
#include "replay/checkpoint_format.h"
#include "replay_test_support.h"
#include "run/lineage_tree.h"
#include "run/run.h"
#include "run/run_directory.h"

extern char** environ;

namespace nigori {
namespace {

using replaytest::Contains;
using replaytest::ReadFile;
using replaytest::TempDir;
using replaytest::WriteFile;
namespace fs = std::filesystem;

const std::string Nigori = std::string(NIGORI_BINARY_DIR) + "/bin/nigori";

RunOptions Options(const fs::path& out, double until, int threads = 1) {
    RunOptions opt;
    opt.outDir = out.string();
    opt.until = until;
    opt.threads = threads;
    opt.quiet = true;
    return opt;
}

/// Runs the case text to `until` in out; returns the exit code.
int RunText(const fs::path& dir, const std::string& text, const fs::path& out, double until,
            int threads = 1) {
    const fs::path casePath = dir / (out.filename().string() + ".toml");
    WriteFile(casePath, text);
    return RunCase(LoadCaseFile(casePath.string()), Options(out, until, threads));
}

std::vector<CheckpointFile> Checkpoints(const fs::path& out) {
    return ListCheckpoints((out / "checkpoints").string());
}

/// State hash of the newest checkpoint of a run.
std::uint64_t FinalHash(const fs::path& out) {
    const auto files = Checkpoints(out);
    if (files.empty()) {
        ADD_FAILURE() << "no checkpoints in " << out;
        return 0;
    }
    return ReadCheckpointFile(files.back().path).stateHash;
}

void Flip(const std::string& path, std::size_t at) {
    std::string bytes = ReadFile(path);
    bytes[at] = static_cast<char>(bytes[at] ^ 0x20);
    WriteFile(path, bytes);
}

using replaytest::Command;

/// Runs the nigori executable with args (no shell), output into a file.
Command RunNigori(const std::vector<std::string>& args, const fs::path& log) {
    return replaytest::RunNigori(args, log);
}

/// A finished parent run: the small dam break to 0.1 s with checkpoints every 0.025 s.
class ReplayCli : public ::testing::Test {
  protected:
    void SetUp() override {
        parent = dir / "parent";
        ASSERT_EQ(RunText(dir.path, replaytest::SmallDamBreakToml(), parent, 0.1), ExitOk);
        files = Checkpoints(parent);
        ASSERT_GE(files.size(), 4u);
        parentHash = FinalHash(parent);
    }
    TempDir dir;
    fs::path parent;
    std::vector<CheckpointFile> files;
    std::uint64_t parentHash = 0;
};

TEST_F(ReplayCli, RunWritesCheckpointsInTimeOrderAndAFinalOne) {
    double previous = -1;
    for (const CheckpointFile& f : files) {
        const Checkpoint c = ReadCheckpointFile(f.path);
        EXPECT_GT(c.counters.time, previous);
        previous = c.counters.time;
        EXPECT_EQ(c.counters.step, f.step);
        EXPECT_FALSE(c.parent.has_value());
        EXPECT_EQ(c.caseText, ReadFile(parent / "case.resolved.toml"));
    }
    EXPECT_NEAR(previous, 0.1, 1e-12);  // the final checkpoint, at the end
    const auto lineage = ReadLineage(parent.string());
    ASSERT_TRUE(lineage.has_value());
    EXPECT_EQ(lineage->caseName, "small_dam");
    EXPECT_FALSE(lineage->parent.has_value());
}

TEST_F(ReplayCli, ResumeAfterDamagedNewestCheckpointContinuesExactly) {
    const fs::path copy = dir / "copy";
    fs::copy(parent, copy, fs::copy_options::recursive);
    // As if the run had been killed after writing a damaged checkpoint: the final one is
    // gone, the one before it is damaged.
    fs::remove(Checkpoints(copy).back().path);
    const std::string damaged = Checkpoints(copy).back().path;
    Flip(damaged, 500);
    ASSERT_EQ(ResumeRun(copy.string(), Options(copy, 0.1, 2)), ExitOk);

    EXPECT_EQ(FinalHash(copy), parentHash);
    EXPECT_TRUE(fs::exists(damaged + ".damaged"));
    EXPECT_EQ(Checkpoints(copy).size(), files.size());
    // The outputs are those of the uninterrupted run.
    EXPECT_EQ(ReadFile(copy / "diagnostics.csv"), ReadFile(parent / "diagnostics.csv"));
    EXPECT_EQ(ReadFile(copy / "energy.csv"), ReadFile(parent / "energy.csv"));
    EXPECT_EQ(ReadFile(copy / "fields/fields.xmf"), ReadFile(parent / "fields/fields.xmf"));
    const auto lineage = ReadLineage(copy.string());
    ASSERT_TRUE(lineage.has_value());
    ASSERT_EQ(lineage->resumes.size(), 1u);
    EXPECT_EQ(lineage->resumes[0].checkpoint,
              fs::path(files[files.size() - 3].path).filename().string());
}

// Issue 15 item 5: an 8 GB file where the newest checkpoint should be (here sparse) aborted
// inspect, resume and branch with bad_alloc; now each refuses it from its header and size, and
// resume falls back to the checkpoint before it.
TEST_F(ReplayCli, AHugeFileWhereACheckpointShouldBeIsRefusedAndResumeFallsBack) {
    const fs::path copy = dir / "huge";
    fs::copy(parent, copy, fs::copy_options::recursive);
    fs::remove(Checkpoints(copy).back().path);
    const std::string huge = Checkpoints(copy).back().path;
    fs::resize_file(huge, std::uintmax_t(8) << 30);
    const Command inspect = RunNigori({"inspect", huge}, dir / "inspect.log");
    EXPECT_NE(inspect.exitCode, 0);
    EXPECT_TRUE(replaytest::Contains(inspect.output, "damaged")) << inspect.output;
    const Command branch =
        RunNigori({"branch", huge, "-o", (dir / "hb").string(), "-q"}, dir / "branch.log");
    EXPECT_NE(branch.exitCode, 0);
    EXPECT_TRUE(replaytest::Contains(branch.output, "damaged")) << branch.output;
    EXPECT_FALSE(fs::exists(dir / "hb"));
    ASSERT_EQ(ResumeRun(copy.string(), Options(copy, 0.1, 2)), ExitOk);
    EXPECT_EQ(FinalHash(copy), parentHash);
    EXPECT_TRUE(fs::exists(huge + ".damaged"));
}

// Issue 15 item 12: a run started with --until T (the parent: 0.1 s of a case with time.end =
// 1 s), killed and resumed without --until, must end at T as the run it was, not at time.end.
TEST_F(ReplayCli, ResumeWithoutUntilContinuesToTheRunsOwnUntil) {
    const fs::path copy = dir / "killed";
    fs::copy(parent, copy, fs::copy_options::recursive);
    fs::remove(Checkpoints(copy).back().path);  // killed before its final checkpoint
    ASSERT_EQ(ResumeRun(copy.string(), Options(copy, -1, 2)), ExitOk);
    EXPECT_EQ(FinalHash(copy), parentHash);
    EXPECT_NEAR(ReadCheckpointFile(Checkpoints(copy).back().path).counters.time, 0.1, 1e-12);
    EXPECT_EQ(ReadFile(copy / "diagnostics.csv"), ReadFile(parent / "diagnostics.csv"));
    EXPECT_TRUE(replaytest::Contains(ReadFile(copy / "run.log"), "the --until the run was"));
    // An explicit --until is the run's stop time from then on.
    ASSERT_EQ(ResumeRun(copy.string(), Options(copy, 0.12, 2)), ExitOk);
    fs::remove(Checkpoints(copy).back().path);
    ASSERT_EQ(ResumeRun(copy.string(), Options(copy, -1, 2)), ExitOk);
    EXPECT_NEAR(ReadCheckpointFile(Checkpoints(copy).back().path).counters.time, 0.12, 1e-12);
}

TEST_F(ReplayCli, ResumeFromTheEndOfAShorterRunContinuesExactly) {
    // The parent stopped at 0.1 s, an output time: going on equals running further at once.
    ASSERT_EQ(ResumeRun(parent.string(), Options(parent, 0.15)), ExitOk);
    const fs::path straight = dir / "straight";
    ASSERT_EQ(RunText(dir.path, replaytest::SmallDamBreakToml(), straight, 0.15), ExitOk);
    EXPECT_EQ(FinalHash(parent), FinalHash(straight));
    EXPECT_EQ(ReadFile(parent / "diagnostics.csv"), ReadFile(straight / "diagnostics.csv"));
    EXPECT_EQ(ReadFile(parent / "energy.csv"), ReadFile(straight / "energy.csv"));
    // At the end already: nothing to do, nothing written.
    const auto before = Checkpoints(parent).size();
    EXPECT_EQ(ResumeRun(parent.string(), Options(parent, 0.15)), ExitOk);
    EXPECT_EQ(Checkpoints(parent).size(), before);
    EXPECT_EQ(ReadFile(parent / "diagnostics.csv"), ReadFile(straight / "diagnostics.csv"));
}

// A stop at an output time that k * every does not write as its literal (35 * 0.01 is
// 0.35000000000000003): the run to --until 0.35 lands where the uninterrupted run passes, so
// going on from it equals running further at once (it landed on the literal 0.35 before, and
// the two differed from there in the last bits).
TEST_F(ReplayCli, ResumeFromAStopAtAnInexactOutputTimeContinuesExactly) {
    ASSERT_NE(35 * 0.01, 0.35);
    const fs::path stopped = dir / "stopped", straight = dir / "straight";
    fs::copy(parent, stopped, fs::copy_options::recursive);
    fs::copy(parent, straight, fs::copy_options::recursive);
    ASSERT_EQ(ResumeRun(stopped.string(), Options(stopped, 0.35)), ExitOk);
    ASSERT_EQ(ResumeRun(stopped.string(), Options(stopped, 0.37)), ExitOk);
    ASSERT_EQ(ResumeRun(straight.string(), Options(straight, 0.37)), ExitOk);
    EXPECT_EQ(FinalHash(stopped), FinalHash(straight));
    EXPECT_EQ(ReadFile(stopped / "diagnostics.csv"), ReadFile(straight / "diagnostics.csv"));
}

TEST_F(ReplayCli, ResumeWithoutAValidCheckpointChangesNothing) {
    for (const CheckpointFile& f : files) Flip(f.path, 300);
    const std::string diagnostics = ReadFile(parent / "diagnostics.csv");
    const std::string lineage = ReadFile(parent / "lineage.toml");
    EXPECT_EQ(ResumeRun(parent.string(), Options(parent, 0.2)), ExitError);
    EXPECT_EQ(ReadFile(parent / "diagnostics.csv"), diagnostics);
    EXPECT_EQ(ReadFile(parent / "lineage.toml"), lineage);
    EXPECT_EQ(Checkpoints(parent).size(), files.size());  // none set aside
}

TEST_F(ReplayCli, ResumeRefusesACheckpointOfAnotherCase) {
    const fs::path other = dir / "other";
    ASSERT_EQ(RunText(dir.path, replaytest::SmallHydrostaticToml(), other, 0.01), ExitOk);
    // Its checkpoint, copied in as the newest of the dam break.
    const std::string foreign = (parent / "checkpoints" / CheckpointFileName(999999)).string();
    fs::copy_file(Checkpoints(other).back().path, foreign);
    const std::string diagnostics = ReadFile(parent / "diagnostics.csv");
    const Command c = RunNigori({"resume", parent.string(), "--until", "0.2"}, dir / "log");
    EXPECT_EQ(c.exitCode, 1) << c.output;
    EXPECT_TRUE(Contains(c.output, foreign)) << c.output;
    EXPECT_TRUE(Contains(c.output, "another case")) << c.output;
    EXPECT_EQ(ReadFile(parent / "diagnostics.csv"), diagnostics);
    EXPECT_TRUE(fs::exists(foreign));
}

TEST_F(ReplayCli, BranchWithUnchangedSettingsReproducesTheParent) {
    const CheckpointFile& from = files[1];
    const fs::path branch = dir / "branch";
    ASSERT_EQ(BranchRun(from.path, {}, Options(branch, 0.1)), ExitOk);
    EXPECT_EQ(FinalHash(branch), parentHash);

    // The branch's diagnostics are the parent's from the branch point on.
    const Checkpoint point = ReadCheckpointFile(from.path);
    const std::string mine = ReadFile(branch / "diagnostics.csv");
    const std::string theirs = ReadFile(parent / "diagnostics.csv");
    const std::string header = theirs.substr(0, theirs.find('\n') + 1);
    const std::string firstRow =
        mine.substr(header.size(), mine.find('\n', header.size()) - header.size() + 1);
    ASSERT_TRUE(Contains(theirs, firstRow)) << firstRow;
    EXPECT_EQ(mine, header + theirs.substr(theirs.find(firstRow)));
    // So is its energy.csv: the budget is the lineage's, carried by the checkpoint.
    const std::string myEnergy = ReadFile(branch / "energy.csv");
    const std::string theirEnergy = ReadFile(parent / "energy.csv");
    const std::string energyHeader = theirEnergy.substr(0, theirEnergy.find('\n') + 1);
    const std::string energyFirst = myEnergy.substr(
        energyHeader.size(), myEnergy.find('\n', energyHeader.size()) - energyHeader.size() + 1);
    ASSERT_TRUE(Contains(theirEnergy, energyFirst)) << energyFirst;
    EXPECT_EQ(myEnergy, energyHeader + theirEnergy.substr(theirEnergy.find(energyFirst)));

    const auto lineage = ReadLineage(branch.string());
    ASSERT_TRUE(lineage && lineage->parent);
    EXPECT_EQ(lineage->parent->checkpoint, fs::absolute(from.path).lexically_normal().string());
    EXPECT_EQ(lineage->parent->stateHash, point.stateHash);
    EXPECT_EQ(lineage->parent->fileHash, point.checksum);
    EXPECT_EQ(lineage->parent->step, from.step);
    EXPECT_TRUE(lineage->parent->changes.empty());
    EXPECT_EQ(fs::path(lineage->parentRun), fs::absolute(parent).lexically_normal());
    // Its checkpoints name the parent too.
    const Checkpoint last = ReadCheckpointFile(Checkpoints(branch).back().path);
    ASSERT_TRUE(last.parent.has_value());
    EXPECT_EQ(last.parent->stateHash, point.stateHash);
}

/// The energy.csv rows of a run resumed from a middle checkpoint are those of the uninterrupted
/// run, bit for bit (shortest round-trip numbers: equal text is equal bits), on another thread
/// count.
TEST_F(ReplayCli, ResumeFromAMiddleCheckpointContinuesEnergyCsvExactly) {
    const fs::path copy = dir / "middle";
    fs::copy(parent, copy, fs::copy_options::recursive);
    const auto all = Checkpoints(copy);
    for (std::size_t k = 2; k < all.size(); ++k) fs::remove(all[k].path);
    ASSERT_EQ(ResumeRun(copy.string(), Options(copy, 0.1, 2)), ExitOk);
    const std::string energy = ReadFile(parent / "energy.csv");
    EXPECT_EQ(ReadFile(copy / "energy.csv"), energy);
    EXPECT_GE(std::count(energy.begin(), energy.end(), '\n'), 5);
}

/// A branch from a checkpoint of format version 2 (no energy counters) or 3 (no buoyant work
/// terms) starts the budget at its state: budget_start is its time in every row, and run.log
/// says so.
void ExpectBranchStartsTheEnergyBudget(const fs::path& dir, const char* fixtureName) {
    const std::string fixture =
        std::string(NIGORI_SOURCE_DIR) + "/tests/data/replay/" + fixtureName;
    const fs::path branch = dir / fixtureName;
    ASSERT_EQ(BranchRun(fixture, {}, Options(branch, 0.006)), ExitOk);
    const std::string energy = ReadFile(branch / "energy.csv");
    std::istringstream in(energy);
    std::string line;
    std::getline(in, line);
    int rows = 0;
    while (std::getline(in, line)) {
        ++rows;
        std::vector<std::string> cells;
        std::istringstream row(line);
        for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
        ASSERT_EQ(cells.size(), 21u) << line;
        EXPECT_EQ(cells[11], "0.003") << line;                      // budget_start
        EXPECT_EQ(cells[9], rows == 1 ? "0" : cells[9]) << line;    // no error at the start
        EXPECT_EQ(cells[18], rows == 1 ? "0" : cells[18]) << line;  // nor a buoyant one
        EXPECT_EQ(cells[19], rows == 1 ? "0" : cells[19]) << line;  // nor projection work
    }
    EXPECT_GE(rows, 2);
    EXPECT_TRUE(Contains(ReadFile(branch / "run.log"),
                         "energy budget of this lineage starts at "
                         "t = 0.003 s"));
}

TEST_F(ReplayCli, BranchFromAVersion2CheckpointStartsTheEnergyBudgetThere) {
    if (sizeof(Real) != 8) GTEST_SKIP() << "the fixture has 8-byte Real";
    ExpectBranchStartsTheEnergyBudget(dir.path, "checkpoint_v2.ckpt");
}

TEST_F(ReplayCli, BranchFromAVersion3CheckpointStartsTheEnergyBudgetThere) {
    if (sizeof(Real) != 8) GTEST_SKIP() << "the fixture has 8-byte Real";
    ExpectBranchStartsTheEnergyBudget(dir.path, "checkpoint_v3.ckpt");
}

TEST_F(ReplayCli, BranchWithChangedPhysicsRecordsTheChangeAndTheTree) {
    const fs::path branch = dir / "cfl";
    ASSERT_EQ(BranchRun(files[1].path, {"time.cfl=0.05"}, Options(branch, 0.075)), ExitOk);
    const auto lineage = ReadLineage(branch.string());
    ASSERT_TRUE(lineage && lineage->parent);
    ASSERT_EQ(lineage->parent->changes.size(), 1u);
    EXPECT_EQ(lineage->parent->changes[0].key, "time.cfl");
    EXPECT_EQ(lineage->parent->changes[0].from, "0.1");
    EXPECT_EQ(lineage->parent->changes[0].to, "0.05");
    EXPECT_TRUE(Contains(ReadFile(branch / "case.resolved.toml"), "cfl = 0.05"));

    const fs::path same = dir / "same";
    ASSERT_EQ(BranchRun(files[2].path, {}, Options(same, 0.1)), ExitOk);
    const std::string tree = LineageTree({same.string(), branch.string(), parent.string()});
    EXPECT_TRUE(Contains(tree, parent.string() + "  case 'small_dam'")) << tree;
    EXPECT_TRUE(Contains(tree, "├── " + branch.string())) << tree;
    EXPECT_TRUE(Contains(tree, "└── " + same.string())) << tree;
    EXPECT_TRUE(Contains(tree, "changed time.cfl 0.1 -> 0.05")) << tree;
    EXPECT_TRUE(Contains(tree, "settings unchanged")) << tree;
    // The parent is found on disk from a branch alone.
    EXPECT_TRUE(Contains(LineageTree({branch.string()}), "case 'small_dam', ")) << tree;
}

TEST_F(ReplayCli, BranchRefusesStateDescribingKeysAndCreatesNothing) {
    const fs::path out = dir / "refused";
    EXPECT_EQ(BranchRun(files[1].path, {"particles.spacing=0.01"}, Options(out, 0.1)), ExitError);
    EXPECT_FALSE(fs::exists(out));
    const Command c =
        RunNigori({"branch", files[1].path, "-o", out.string(), "--set", "particles.spacing=0.01"},
                  dir / "log");
    EXPECT_NE(c.exitCode, 0);
    EXPECT_TRUE(Contains(c.output, "particles.spacing")) << c.output;
    EXPECT_FALSE(fs::exists(out));
    const std::vector<std::vector<std::string>> refused = {
        {"fluid.0.box=[0.0, 0.0, 0.1, 0.2]"},
        {"domain.lower=[-1, -1]", "domain.upper=[2, 2]"},
        {"wall.0.solid_side=left"},
        {"particles.smoothing_ratio=1.5"}};
    for (const auto& sets : refused) {
        EXPECT_EQ(BranchRun(files[1].path, sets, Options(out, 0.1)), ExitError) << sets[0];
        EXPECT_FALSE(fs::exists(out)) << sets[0];
    }
    // An existing, non-empty OUT2 is refused too.
    EXPECT_EQ(BranchRun(files[1].path, {}, Options(parent, 0.1)), ExitError);
}

/// Each kind of damage, through `nigori branch` and `nigori inspect`: a non-zero exit, the
/// file and the problem named, OUT2 not created.
TEST_F(ReplayCli, DamagedCheckpointsAreRejectedByTheCommands) {
    namespace ck = checkpointformat;
    const std::string good = ReadFile(files[1].path);
    const auto reseal = [](std::string b) {
        const std::size_t body = b.size() - ck::ChecksumBytes;
        const std::uint64_t sum = Checksum(b.data(), body);
        for (std::size_t k = 0; k < 8; ++k)
            b[body + k] = static_cast<char>((sum >> (8 * k)) & 0xff);
        return b;
    };
    struct Damage {
        const char* name;
        std::string bytes;
        const char* problem;
    };
    std::string flipped = good;
    flipped[good.size() / 2] ^= 0x01;
    std::string magic = good;
    magic[1] = 'X';
    std::string newer = good;
    newer[ck::OffsetVersion] = static_cast<char>(CheckpointFormatVersion + 1);
    const std::string newerProblem =
        fmt::format("format version {} is newer", CheckpointFormatVersion + 1);
    std::string real = good;
    real[ck::OffsetRealBytes] = sizeof(Real) == 8 ? 4 : 8;
    const std::vector<Damage> damages = {
        {"truncated", good.substr(0, good.size() - 100), "truncated"},
        {"flipped", flipped, "checksum mismatch"},
        {"magic", magic, "wrong magic"},
        {"newer", reseal(newer), newerProblem.c_str()},
        {"real", reseal(real), "-byte Real"},
    };
    for (const Damage& d : damages) {
        const std::string path = (dir / (std::string(d.name) + ".ckpt")).string();
        WriteFile(path, d.bytes);
        const fs::path out = dir / (std::string(d.name) + "_out");
        const Command branch = RunNigori({"branch", path, "-o", out.string()}, dir / "log");
        EXPECT_EQ(branch.exitCode, 1) << d.name << ": " << branch.output;
        EXPECT_TRUE(Contains(branch.output, path)) << branch.output;
        EXPECT_TRUE(Contains(branch.output, d.problem)) << branch.output;
        EXPECT_FALSE(fs::exists(out)) << d.name;
        const Command inspect = RunNigori({"inspect", path, "--json"}, dir / "log");
        EXPECT_EQ(inspect.exitCode, 1) << d.name;
        EXPECT_TRUE(Contains(inspect.output, d.problem)) << inspect.output;
        EXPECT_EQ(ReadFile(path), d.bytes);  // nothing overwritten
    }
}

TEST_F(ReplayCli, InspectJsonHasTheContractKeys) {
    const Checkpoint c = ReadCheckpointFile(files.back().path);
    const Command r = RunNigori({"inspect", files.back().path, "--json"}, dir / "log");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const std::string& j = r.output;
    EXPECT_EQ(j.front(), '{');
    EXPECT_EQ(std::count(j.begin(), j.end(), '\n'), 1);  // one object on one line
    EXPECT_TRUE(Contains(j, fmt::format("\"format_version\": {}", CheckpointFormatVersion))) << j;
    EXPECT_TRUE(Contains(j, "\"energy\": {\"since\": 0, ")) << j;
    EXPECT_TRUE(Contains(j, fmt::format("\"time\": {}", c.counters.time))) << j;
    EXPECT_TRUE(Contains(j, fmt::format("\"step\": {}", c.counters.step))) << j;
    EXPECT_TRUE(Contains(j, fmt::format("\"n_particles\": {}", c.particleCount))) << j;
    EXPECT_TRUE(Contains(j, fmt::format("\"state_hash\": \"{}\"", HashText(c.stateHash)))) << j;
    EXPECT_TRUE(Contains(j, "\"checksum_ok\": true")) << j;
    EXPECT_TRUE(Contains(j, "\"parent\": null")) << j;
    EXPECT_TRUE(Contains(j, "\"case\": \"small_dam\"")) << j;

    const fs::path branch = dir / "b";
    ASSERT_EQ(BranchRun(files[1].path, {"time.cfl=0.08"}, Options(branch, 0.075)), ExitOk);
    const Command b = RunNigori({"inspect", Checkpoints(branch).back().path, "--json"}, dir / "l");
    EXPECT_TRUE(Contains(b.output, "\"parent\": {\"checkpoint\": ")) << b.output;
    EXPECT_TRUE(Contains(b.output, "{\"key\": \"time.cfl\", \"from\": \"0.1\", \"to\": \"0.08\"}"))
        << b.output;
    const Command text = RunNigori({"inspect", files.back().path}, dir / "log");
    EXPECT_EQ(text.exitCode, 0);
    EXPECT_TRUE(Contains(text.output, "checksum       ok")) << text.output;
}

TEST_F(ReplayCli, CheckpointSettingsDoNotChangeTheTrajectory) {
    // Only wall-time checkpoints (every 30 ms), the newest 2 kept.
    const std::string text = replaytest::SmallDamBreakToml(0.0);
    const fs::path out = dir / "wall";
    const fs::path casePath = dir / "wall.toml";
    WriteFile(casePath, text);
    const Case c = LoadCaseFile(
        casePath.string(), {"output.checkpoint_wall_minutes=0.0005", "output.checkpoint_keep=2"});
    ASSERT_EQ(RunCase(c, Options(out, 0.1)), ExitOk);
    EXPECT_EQ(FinalHash(out), parentHash);
    EXPECT_EQ(Checkpoints(out).size(), 2u);
}

/// Starts `nigori run` for a long time, sends sig once it has written two checkpoints, checks
/// the exit and the message, then resumes it and compares with an uninterrupted run.
void InterruptAndResume(const fs::path& dir, int sig, const char* name) {
    const fs::path out = dir / (std::string("killed_") + name);
    const fs::path casePath = dir / "killed.toml";
    WriteFile(casePath, replaytest::SmallDamBreakToml(0.01));
    std::vector<std::string> args = {Nigori,    "run", casePath.string(), "-o", out.string(),
                                     "--until", "100", "--threads",       "1",  "-q"};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const fs::path log = dir / (std::string(name) + ".log");
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    pid_t pid = 0;
    ASSERT_EQ(posix_spawn(&pid, Nigori.c_str(), &actions, nullptr, argv.data(), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
    // Wait for the second periodic checkpoint (the run is well under way), then signal it.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (Checkpoints(out).size() < 2 && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ASSERT_EQ(kill(pid, sig), 0);
    int status = 0;
    waitpid(pid, &status, 0);
    const std::string message = ReadFile(log);
    ASSERT_TRUE(WIFEXITED(status)) << message;
    EXPECT_EQ(WEXITSTATUS(status), ExitInterrupted) << message;
    EXPECT_TRUE(Contains(message, name)) << message;
    EXPECT_TRUE(Contains(message, "nigori resume " + out.string())) << message;

    const Checkpoint last = ReadCheckpointFile(Checkpoints(out).back().path);
    const double until = static_cast<double>(last.counters.time) + 0.03;
    ASSERT_LT(until, 100.0);
    ASSERT_EQ(ResumeRun(out.string(), Options(out, until)), ExitOk);
    const fs::path straight = dir / (std::string("straight_") + name);
    ASSERT_EQ(RunText(dir, replaytest::SmallDamBreakToml(0.01), straight, until), ExitOk);
    EXPECT_EQ(FinalHash(out), FinalHash(straight));
}

TEST_F(ReplayCli, SigtermWritesACheckpointAndResumeContinuesExactly) {
    InterruptAndResume(dir.path, SIGTERM, "SIGTERM");
}

TEST_F(ReplayCli, SigintWritesACheckpointAndResumeContinuesExactly) {
    InterruptAndResume(dir.path, SIGINT, "SIGINT");
}

}  // namespace
}  // namespace nigori

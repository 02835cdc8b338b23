// The state hashes of run, resume, branch and the shell, pinned on reference cases: a
// refactoring of the run layer or of the time step must leave every one of them bit for bit.
//
// The pins are of this build's floating-point results (x86-64, GCC, the release preset). A
// change that is meant to change the numerics (a new default, a fixed formula) changes them:
// then run this test, check that only that change moved them, and copy the new values that
// the failure messages print into Pins below, saying why in the commit message.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <regex>
#include <set>

#include "replay/checkpoint.h"
#include "replay_test_support.h"
#include "run/run_directory.h"

namespace nigori {
namespace {

using replaytest::Command;
using replaytest::ReadFile;
using replaytest::RunNigori;
using replaytest::TempDir;
using replaytest::WriteFile;
namespace fs = std::filesystem;

const std::string Cases = std::string(NIGORI_SOURCE_DIR) + "/cases/";

/// The pinned hashes (HashText form).
struct Pins {
    /// cases/turbid_lock.toml, 2 cm, to t = 0.1 s: Model-2, k-epsilon, pick-up, current front.
    static constexpr const char* turbidRun = "68144cb2e63cd8e7";
    /// Branched from its t = 0.05 s checkpoint with sediment.model = "model_1", to 0.1 s.
    static constexpr const char* turbidBranch = "b59283d0a3b9c633";
    /// cases/lock_exchange.toml, 2 cm, to t = 0.1 s: the default numerics.
    static constexpr const char* lockRun = "b6bb4cde618379c9";
    /// cases/dambreak_ko1996.toml, L/20, to t = 0.1 s, multigrid preconditioner.
    static constexpr const char* damRun = "4bee053d33c8a291";
};

/// State hash of the newest checkpoint of a run directory.
std::string NewestHash(const fs::path& run) {
    const auto files = ListCheckpoints((run / "checkpoints").string());
    if (files.empty()) {
        ADD_FAILURE() << "no checkpoints in " << run;
        return "";
    }
    return HashText(ReadCheckpointFile(files.back().path).stateHash);
}

/// The checkpoint of a run at simulated time t (s).
std::string CheckpointAt(const fs::path& run, double t) {
    for (const CheckpointFile& f : ListCheckpoints((run / "checkpoints").string())) {
        if (std::abs(static_cast<double>(ReadCheckpointFile(f.path).counters.time) - t) < 1e-12)
            return f.path;
    }
    ADD_FAILURE() << "no checkpoint at t = " << t << " in " << run;
    return "";
}

/// The names in a run directory and in its fields/ and checkpoints/ folders, without the
/// step numbers ("fields/fields_*.h5").
std::set<std::string> Entries(const fs::path& run) {
    static const std::regex digits(R"(_\d+\.)");
    std::set<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(run)) {
        const std::string rel = fs::relative(e.path(), run).string();
        names.insert(std::regex_replace(rel, digits, "_*."));
    }
    return names;
}

/// Every "state hash H" the shell printed, in order.
std::vector<std::string> ShellHashes(const std::string& output) {
    static const std::regex pattern(R"(state hash ([0-9a-f]+))");
    std::vector<std::string> out;
    for (auto it = std::sregex_iterator(output.begin(), output.end(), pattern);
         it != std::sregex_iterator(); ++it)
        out.push_back((*it)[1].str());
    return out;
}

const std::vector<std::string> TurbidSettings = {"--set", "particles.spacing=0.02", "--set",
                                                 "output.checkpoint_every=0.05"};

TEST(StatePins, TurbidLockRunResumeBranchAndShell) {
    TempDir dir;
    const fs::path run = dir / "run";
    std::vector<std::string> args = {"run",       Cases + "turbid_lock.toml",
                                     "-o",        run.string(),
                                     "--until",   "0.1",
                                     "--threads", "2",
                                     "--quiet"};
    args.insert(args.end(), TurbidSettings.begin(), TurbidSettings.end());
    Command c = RunNigori(args, dir / "run.txt");
    ASSERT_EQ(c.exitCode, 0) << c.output;
    EXPECT_EQ(NewestHash(run), Pins::turbidRun) << "nigori run";

    // resume: from the t = 0.05 s checkpoint, on one thread.
    const fs::path resumed = dir / "resumed";
    fs::copy(run, resumed, fs::copy_options::recursive);
    for (const CheckpointFile& f : ListCheckpoints((resumed / "checkpoints").string()))
        if (f.path != CheckpointAt(resumed, 0.05)) fs::remove(f.path);
    c = RunNigori({"resume", resumed.string(), "--until", "0.1", "--threads", "1", "--quiet"},
                  dir / "resume.txt");
    ASSERT_EQ(c.exitCode, 0) << c.output;
    EXPECT_EQ(NewestHash(resumed), Pins::turbidRun) << "nigori resume";

    // branch: Model-1 from t = 0.05 s.
    const fs::path branch = dir / "branch";
    c = RunNigori({"branch", CheckpointAt(run, 0.05), "-o", branch.string(), "--set",
                   "sediment.model=\"model_1\"", "--until", "0.1", "--threads", "1", "--quiet"},
                  dir / "branch.txt");
    ASSERT_EQ(c.exitCode, 0) << c.output;
    EXPECT_EQ(NewestHash(branch), Pins::turbidBranch) << "nigori branch";

    // The shell: the same run and the same branch, made in memory; save writes a run
    // directory whose checkpoint has the branch's state.
    const fs::path saved = dir / "saved";
    WriteFile(dir / "session.txt", fmt::format("load {}turbid_lock.toml particles.spacing=0.02\n"
                                               "run until 0.05\n"
                                               "branch m1 sediment.model=model_1\n"
                                               "run until 0.1\n"
                                               "status\n"
                                               "switch m1\n"
                                               "run until 0.1\n"
                                               "status\n"
                                               "save {}\n",
                                               Cases, saved.string()));
    c = RunNigori({"shell", "--threads", "1"}, dir / "shell.txt", dir / "session.txt");
    ASSERT_EQ(c.exitCode, 0) << c.output;
    const auto hashes = ShellHashes(c.output);
    ASSERT_EQ(hashes.size(), 2u) << c.output;
    EXPECT_EQ(hashes[0], Pins::turbidRun) << "shell: run";
    EXPECT_EQ(hashes[1], Pins::turbidBranch) << "shell: branch";
    EXPECT_EQ(NewestHash(saved), Pins::turbidBranch) << "shell: save";
    // save writes the files of a run directory, as nigori run does.
    EXPECT_EQ(Entries(saved), Entries(run));
}

TEST(StatePins, LockExchangeRun) {
    TempDir dir;
    const fs::path run = dir / "run";
    const Command c =
        RunNigori({"run", Cases + "lock_exchange.toml", "-o", run.string(), "--until", "0.1",
                   "--threads", "2", "--quiet", "--set", "particles.spacing=0.02"},
                  dir / "run.txt");
    ASSERT_EQ(c.exitCode, 0) << c.output;
    EXPECT_EQ(NewestHash(run), Pins::lockRun);
}

TEST(StatePins, DamBreakRunWithMultigrid) {
    TempDir dir;
    const fs::path run = dir / "run";
    const Command c =
        RunNigori({"run", Cases + "dambreak_ko1996.toml", "-o", run.string(), "--until", "0.1",
                   "--threads", "2", "--quiet", "--set", "particles.spacing=0.0073", "--set",
                   "pressure.preconditioner=\"amg\""},
                  dir / "run.txt");
    ASSERT_EQ(c.exitCode, 0) << c.output;
    EXPECT_EQ(NewestHash(run), Pins::damRun);
}

}  // namespace
}  // namespace nigori

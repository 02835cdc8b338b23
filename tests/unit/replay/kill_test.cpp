// Issue 15 item 3 and the kill test: a run killed with SIGKILL at any moment, including
// between its final checkpoint and its final outputs, and then continued (nigori resume, or
// nigori run --overwrite when it had no checkpoint yet) ends with the files of the run that
// was never killed: the same CSV files byte for byte, the same field files, the same
// checkpoints with the same states, no temporaries left.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <thread>

#include "replay/checkpoint.h"
#include "replay_test_support.h"
#include "run/run_directory.h"

namespace nigori {
namespace {

using replaytest::Contains;
using replaytest::ReadFile;
using replaytest::TempDir;
namespace fs = std::filesystem;

/// The turbid lock release, coarse and short, with every output often: 0.2 s, a checkpoint
/// every 5 ms, sediment (deposit.csv) and a front probe (front.csv).
std::vector<std::string> RunArgs(const fs::path& out) {
    return {"run",       std::string(NIGORI_SOURCE_DIR) + "/cases/turbid_lock.toml",
            "-o",        out.string(),
            "--until",   "0.2",
            "--set",     "particles.spacing=0.02",
            "--set",     "output.checkpoint_every=0.005",
            "--set",     "output.field_every=0.05",
            "--set",     "output.diagnostics_every=0.01",
            "--threads", "1",
            "-q"};
}

/// What a run directory holds, as compared: the CSV files and fields.xmf byte for byte, the
/// field files by name, the checkpoints by name and state hash, and any temporary.
std::string Summary(const fs::path& out) {
    std::string s;
    for (const char* name :
         {"diagnostics.csv", "energy.csv", "front.csv", "deposit.csv", "fields/fields.xmf"})
        s += std::string("== ") + name + "\n" + ReadFile(out / name);
    std::vector<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(out)) {
        const std::string rel = fs::relative(e.path(), out).string();
        if (e.is_regular_file() && rel.rfind("fields/", 0) == 0) names.push_back(rel);
        if (e.path().extension() == ".tmp" || e.path().extension() == ".damaged")
            names.push_back("LEFT OVER " + rel);
    }
    std::sort(names.begin(), names.end());
    for (const std::string& n : names) s += n + "\n";
    for (const CheckpointFile& f : RunDirectory(out).ListCheckpoints())
        s += fs::path(f.path).filename().string() + " " +
             HashText(ReadCheckpointFile(f.path).stateHash) + "\n";
    return s;
}

/// Watches out, out/fields and out/checkpoints for files created or renamed into them.
class Watch {
  public:
    explicit Watch(const fs::path& out) : fd(inotify_init1(IN_NONBLOCK | IN_CLOEXEC)) {
        for (const fs::path& d : {out, out / "fields", out / "checkpoints"}) {
            fs::create_directories(d);  // empty folders: out is still a new run directory
            inotify_add_watch(fd, d.c_str(), IN_CREATE | IN_MOVED_TO);
        }
    }
    ~Watch() { close(fd); }
    Watch(const Watch&) = delete;
    Watch& operator=(const Watch&) = delete;
    /// Events read so far (waits up to a millisecond for more).
    int Poll() {
        alignas(inotify_event) char buffer[16384];
        for (;;) {
            const ssize_t got = read(fd, buffer, sizeof buffer);
            if (got <= 0) break;
            for (ssize_t at = 0; at < got;) {
                const auto* e = reinterpret_cast<const inotify_event*>(buffer + at);
                ++events;
                at += static_cast<ssize_t>(sizeof(inotify_event) + e->len);
            }
        }
        return events;
    }

  private:
    int fd;
    int events = 0;
};

/// Whether pid has ended (reaped; its status in status).
bool Ended(pid_t pid, int& status) { return waitpid(pid, &status, WNOHANG) == pid; }

TEST(KillTest, ARunKilledAtTwentyMomentsEndsAsTheUninterruptedRun) {
    TempDir dir;
    // The uninterrupted run, counting its file events.
    const fs::path reference = dir / "reference";
    int totalEvents = 0;
    {
        Watch watch(reference);
        const pid_t pid = replaytest::StartNigori(RunArgs(reference), dir / "reference.log");
        ASSERT_GT(pid, 0);
        int status = 0;
        while (!Ended(pid, status)) {
            watch.Poll();
            std::this_thread::sleep_for(std::chrono::microseconds(200));
        }
        totalEvents = watch.Poll();
        ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
            << ReadFile(dir / "reference.log");
    }
    ASSERT_GT(totalEvents, 40);
    const std::string expected = Summary(reference);
    ASSERT_TRUE(Contains(expected, "deposit.csv\ntime,x,y,mass_per_area\n"));
    ASSERT_FALSE(Contains(expected, "LEFT OVER"));

    // Kill moments: after the k-th file event and a delay of 0 to 3 ms. The last six events
    // (the final field file, its index and the final checkpoint, each a temporary and a
    // rename) and the first ones are always among them; the rest are drawn (fixed seed).
    std::mt19937_64 rng(20261217);
    std::vector<int> moments = {1, 2, 3};
    for (int k = 6; k >= 1; --k) moments.push_back(totalEvents - k);
    std::uniform_int_distribution<int> pick(1, totalEvents - 1);
    while (moments.size() < 20) moments.push_back(pick(rng));
    std::uniform_int_distribution<int> delay(0, 3000);  // µs

    int resumed = 0, restarted = 0, finishedFirst = 0;
    for (std::size_t k = 0; k < moments.size(); ++k) {
        SCOPED_TRACE("kill " + std::to_string(k) + " after file event " +
                     std::to_string(moments[k]) + " of " + std::to_string(totalEvents));
        const fs::path out = dir / ("killed_" + std::to_string(k));
        {
            Watch watch(out);
            const pid_t pid = replaytest::StartNigori(RunArgs(out), out.string() + ".log");
            ASSERT_GT(pid, 0);
            int status = 0;
            bool ended = false;
            while (!(ended = Ended(pid, status)) && watch.Poll() < moments[k])
                std::this_thread::sleep_for(std::chrono::microseconds(50));
            if (!ended) {
                std::this_thread::sleep_for(std::chrono::microseconds(delay(rng)));
                kill(pid, SIGKILL);
                waitpid(pid, &status, 0);
            }
            if (ended || !WIFSIGNALED(status)) ++finishedFirst;
        }
        // Continue it as a user would.
        const bool hasCheckpoint = !RunDirectory(out).ListCheckpoints().empty();
        std::vector<std::string> again = {"resume", out.string(), "-q"};
        if (!hasCheckpoint) {
            again = RunArgs(out);
            again.push_back("--overwrite");
        }
        const replaytest::Command c = replaytest::RunNigori(again, out.string() + ".again.log");
        ASSERT_EQ(c.exitCode, 0) << c.output;
        ++(hasCheckpoint ? resumed : restarted);
        EXPECT_EQ(Summary(out), expected);
        fs::remove_all(out);
    }
    // Most kills land inside the run (a few may come as it ends).
    EXPECT_LE(finishedFirst, 3);
    std::cout << "[ kill test ] " << moments.size() << " kills over " << totalEvents
              << " file events: " << resumed << " resumed, " << restarted << " started again, "
              << finishedFirst << " ended before the kill\n";
}

/// The state a kill between the final checkpoint and the final outputs leaves (or a build
/// that wrote the checkpoint first): resume, which takes no step, writes what is missing.
TEST(KillTest, AResumeAtTheEndWritesTheFinalOutputsThatAreMissing) {
    TempDir dir;
    const fs::path reference = dir / "reference";
    ASSERT_EQ(replaytest::RunNigori(RunArgs(reference), dir / "reference.log").exitCode, 0);
    const std::string expected = Summary(reference);
    const fs::path out = dir / "out";
    fs::copy(reference, out, fs::copy_options::recursive);
    // Drop the last rows of every CSV file and the last field file (leaving its temporary).
    for (const char* name : {"diagnostics.csv", "energy.csv", "front.csv", "deposit.csv"}) {
        const std::string text = ReadFile(out / name);
        const std::size_t last = text.rfind('\n', text.size() - 2) + 1;
        const std::string lastTime = text.substr(last, text.find(',', last) - last + 1);  // "t,"
        std::string kept;
        std::size_t begin = 0;
        while (begin < text.size()) {
            const std::size_t end = text.find('\n', begin);
            const std::string line = text.substr(begin, end - begin + 1);
            if (line.rfind(lastTime, 0) != 0) kept += line;
            begin = end + 1;
        }
        ASSERT_LT(kept.size(), text.size()) << name;
        replaytest::WriteFile(out / name, kept);
    }
    std::vector<fs::path> fields;
    for (const auto& e : fs::directory_iterator(out / "fields"))
        if (e.path().extension() == ".h5") fields.push_back(e.path());
    std::sort(fields.begin(), fields.end());
    ASSERT_GE(fields.size(), 2u);
    fs::rename(fields.back(), fields.back().string() + ".tmp");

    const replaytest::Command c =
        replaytest::RunNigori({"resume", out.string()}, dir / "resume.log");
    ASSERT_EQ(c.exitCode, 0) << c.output;
    EXPECT_TRUE(Contains(c.output, "0 steps")) << c.output;
    EXPECT_TRUE(Contains(c.output, "removed 1 temporary file")) << c.output;
    EXPECT_EQ(Summary(out), expected);
}

}  // namespace
}  // namespace nigori

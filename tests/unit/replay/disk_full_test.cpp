// A full disk while a run writes (issue 15 item 7). On a small tmpfs filled so that only so many
// bytes are left, at many levels: `nigori resume` of a finished run in its own directory, and
// `nigori run` and `nigori branch` into a new directory beside it. Every write error must end
// as a message naming the file and exit status 1 (never a signal); nothing written before is
// lost (the finished run's files are kept, its CSV rows and log as a prefix, its newest
// checkpoint readable by `nigori inspect`); no CSV ends in a partial row; no .tmp file is left
// behind; frames and movies are whole or absent. `nigori render` (frames and a movie) is tried
// at each level too, `nigori report` at four. Mounting needs root: the test is skipped with a
// message where it is not allowed.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <map>

#include "replay_test_support.h"

namespace nigori {
namespace {

using replaytest::Contains;
using replaytest::ReadFile;
using replaytest::TempDir;
using replaytest::WriteFile;
namespace fs = std::filesystem;

/// A tmpfs of a given size mounted at a directory for the life of the object.
class SmallTmpfs {
  public:
    SmallTmpfs(fs::path where, std::uint64_t bytes) : path(std::move(where)) {
        fs::create_directories(path);
        const std::string options = "size=" + std::to_string(bytes) + ",mode=0755";
        if (::mount("tmpfs", path.c_str(), "tmpfs", MS_NOSUID | MS_NODEV, options.c_str()) != 0)
            error = std::strerror(errno);
    }
    ~SmallTmpfs() {
        if (error.empty()) ::umount2(path.c_str(), MNT_DETACH);
        std::error_code ec;
        fs::remove(path, ec);
    }
    SmallTmpfs(const SmallTmpfs&) = delete;
    SmallTmpfs& operator=(const SmallTmpfs&) = delete;

    /// Bytes a file may still take.
    std::uint64_t Free() const {
        struct statvfs s {};
        if (::statvfs(path.c_str(), &s) != 0) return 0;
        return static_cast<std::uint64_t>(s.f_bavail) * s.f_frsize;
    }
    /// Removes everything on it.
    void Clear() const {
        for (const auto& entry : fs::directory_iterator(path)) fs::remove_all(entry.path());
    }
    /// Writes a filler file so that about `left` bytes stay free (0: none).
    void LeaveFree(std::uint64_t left) const {
        const std::uint64_t free = Free();
        if (free <= left) return;
        const int fd = ::open((path / "filler").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ASSERT_GE(fd, 0) << std::strerror(errno);
        const std::string block(1 << 16, 'x');
        std::uint64_t remaining = free - left;  // B still to write
        while (remaining > 0) {
            const std::size_t n =
                static_cast<std::size_t>(std::min<std::uint64_t>(remaining, block.size()));
            const ssize_t got = ::write(fd, block.data(), n);
            if (got <= 0) break;  // full already
            remaining -= static_cast<std::uint64_t>(got);
        }
        ::close(fd);
    }

    fs::path path;
    std::string error;  ///< why mounting failed ("" if mounted)
};

/// Every regular file under root, by path relative to it, with its contents.
std::map<std::string, std::string> Files(const fs::path& root) {
    std::map<std::string, std::string> out;
    for (const auto& entry : fs::recursive_directory_iterator(root))
        if (entry.is_regular_file())
            out[fs::relative(entry.path(), root).string()] = ReadFile(entry.path());
    return out;
}

/// The files under root whose names end in ".tmp".
std::vector<std::string> TmpFiles(const fs::path& root) {
    std::vector<std::string> out;
    for (const auto& entry : fs::recursive_directory_iterator(root)) {
        const std::string name = entry.path().filename().string();
        if (name.size() >= 4 && name.compare(name.size() - 4, 4, ".tmp") == 0)
            out.push_back(entry.path().string());
    }
    return out;
}

bool EndsWith(const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

/// The CSV files under root that end in a partial row (a write cut short by the full disk).
std::vector<std::string> CutCsvFiles(const fs::path& root) {
    std::vector<std::string> out;
    for (const auto& entry : fs::recursive_directory_iterator(root)) {
        if (!EndsWith(entry.path().string(), ".csv")) continue;
        const std::string text = ReadFile(entry.path());
        if (!text.empty() && text.back() != '\n') out.push_back(entry.path().string());
    }
    return out;
}

/// The newest checkpoint of a run directory ("" for none).
std::string NewestCheckpoint(const fs::path& run) {
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(run / "checkpoints", ec))
        if (EndsWith(entry.path().string(), ".ckpt")) names.push_back(entry.path().string());
    std::sort(names.begin(), names.end());
    return names.empty() ? "" : names.back();
}

/// How a command on the full disk ended: exit 0 or 1 (an I/O error is exit 1, never a signal
/// or another status), and a failure's message names the file on the small disk.
void ExpectCleanEnd(const replaytest::Command& c, const fs::path& disk, const std::string& what) {
    EXPECT_TRUE(c.exitCode == 0 || c.exitCode == 1)
        << what << ": exit status " << c.exitCode << " (>128: a signal)\n"
        << c.output;
    if (c.exitCode != 0) {
        EXPECT_TRUE(Contains(c.output, "error: ")) << what << ":\n" << c.output;
        EXPECT_TRUE(Contains(c.output, disk.string() + "/")) << what << ": no file named\n"
                                                             << c.output;
    }
}

/// The newest checkpoint of run reads back with `nigori inspect`.
void ExpectReadableCheckpoint(const fs::path& run, const fs::path& log, const std::string& what) {
    const std::string newest = NewestCheckpoint(run);
    ASSERT_FALSE(newest.empty()) << what << ": no checkpoint left in " << run;
    const replaytest::Command c = replaytest::RunNigori({"inspect", newest}, log);
    EXPECT_EQ(c.exitCode, 0) << what << ": " << newest << "\n" << c.output;
}

/// What a resume in place may change of the finished run `before` (now `after`): the CSV files
/// and run.log only grow, lineage.toml is rewritten whole, fields.xmf and the checkpoints are
/// replaced by newer ones; every other file is kept as it was.
void ExpectNothingLost(const std::map<std::string, std::string>& before,
                       const std::map<std::string, std::string>& after, const std::string& what) {
    for (const auto& [name, text] : before) {
        const auto found = after.find(name);
        if (EndsWith(name, ".ckpt")) continue;  // older ones are pruned (checkpoint_keep)
        ASSERT_NE(found, after.end()) << what << ": " << name << " was removed";
        const std::string& now = found->second;
        if (EndsWith(name, ".csv") || name == "run.log") {
            EXPECT_EQ(now.substr(0, text.size()), text) << what << ": " << name << " lost rows";
        } else if (name == "lineage.toml") {
            EXPECT_GE(now.size(), text.size()) << what << ": " << name << " was cut";
        } else if (name == "fields/fields.xmf") {
            for (std::size_t at = text.find("fields_"); at != std::string::npos;
                 at = text.find("fields_", at + 1)) {
                const std::string file = text.substr(at, 19);  // fields_<8 digits>.h5
                EXPECT_TRUE(Contains(now, file)) << what << ": " << file << " left the index";
            }
        } else {
            EXPECT_EQ(now, text) << what << ": " << name << " changed";
        }
    }
}

TEST(DiskFull, EveryWriteErrorEndsCleanlyAndLosesNothing) {
    if (::geteuid() != 0)
        GTEST_SKIP() << "mounting a tmpfs needs root; the full-disk test is skipped";
    TempDir dir;
    const fs::path casePath = dir / "dam.toml";
    WriteFile(casePath, replaytest::SmallDamBreakToml());
    const SmallTmpfs disk(dir / "disk", 24u << 20);
    if (!disk.error.empty())
        GTEST_SKIP() << "cannot mount a tmpfs at " << disk.path << " (" << disk.error
                     << "); the full-disk test is skipped";
    const fs::path log = dir / "log";
    const std::vector<std::string> frames = {"--set", "output.frame_every=0.025", "--set",
                                             "output.frame_size=320x200"};

    // The finished run every level starts from, kept off the small disk.
    const fs::path pristine = dir / "a";
    {
        std::vector<std::string> args = {
            "run", casePath.string(), "-o", pristine.string(), "--until", "0.05", "-q"};
        args.insert(args.end(), frames.begin(), frames.end());
        const replaytest::Command c = replaytest::RunNigori(args, log);
        ASSERT_EQ(c.exitCode, 0) << c.output;
    }
    const std::map<std::string, std::string> finished = Files(pristine);
    const fs::path a = disk.path / "a";
    const auto reset = [&] {
        disk.Clear();
        fs::copy(pristine, a, fs::copy_options::recursive);
    };
    const std::vector<std::string> resume = {"resume", a.string(), "--until", "0.1", "-q"};
    std::vector<std::string> fresh = {
        "run", casePath.string(), "-o", (disk.path / "b").string(), "--until", "0.05", "-q"};
    fresh.insert(fresh.end(), frames.begin(), frames.end());

    // How much each command writes on a disk with room.
    reset();
    const std::uint64_t free0 = disk.Free();
    {
        const replaytest::Command c = replaytest::RunNigori(resume, log);
        ASSERT_EQ(c.exitCode, 0) << c.output;
    }
    const std::uint64_t resumeBytes = free0 - disk.Free();
    reset();
    {
        const replaytest::Command c = replaytest::RunNigori(fresh, log);
        ASSERT_EQ(c.exitCode, 0) << c.output;
    }
    const std::uint64_t freshBytes = free0 - disk.Free();
    // nigori render writes nothing but PNG frames and a movie (ffmpeg's).
    const fs::path png = disk.path / "png", movie = disk.path / "m.mp4";
    const std::vector<std::string> render = {"render",     pristine.string(), "-o",
                                             png.string(), "--movie",         movie.string(),
                                             "--size",     "640x360",         "-q"};
    reset();
    {
        const replaytest::Command c = replaytest::RunNigori(render, log);
        ASSERT_EQ(c.exitCode, 0) << c.output;
    }
    const std::uint64_t renderBytes = free0 - disk.Free();
    // A movie alone: ffmpeg exits 0 with a movie cut short by a full disk.
    const std::vector<std::string> movieOnly = {
        "render", pristine.string(), "--movie", movie.string(), "--size", "640x360", "-q"};
    reset();
    {
        const replaytest::Command c = replaytest::RunNigori(movieOnly, log);
        ASSERT_EQ(c.exitCode, 0) << c.output;
    }
    const std::uint64_t movieBytes = free0 - disk.Free();
    // nigori report (matplotlib's figures, the panels, report.md) of the finished run.
    const fs::path reportDir = disk.path / "report";
    const std::vector<std::string> report = {"report", pristine.string(), "-o", reportDir.string()};
    reset();
    {
        const replaytest::Command c = replaytest::RunNigori(report, log);
        ASSERT_EQ(c.exitCode, 0) << c.output;
    }
    const std::uint64_t reportBytes = free0 - disk.Free();
    ASSERT_GT(resumeBytes, 0u);
    ASSERT_LT(3 * (resumeBytes + freshBytes), free0) << "the tmpfs is too small for the levels";

    // Levels: nothing left, a few pages, then fractions of what the command needs.
    int failed = 0, succeeded = 0;
    std::string outcomes;
    const auto tally = [&](const std::string& what, const replaytest::Command& c) {
        (c.exitCode == 0 ? succeeded : failed) += 1;
        std::string first = c.output.substr(0, c.output.find('\n'));
        outcomes += what + ": exit " + std::to_string(c.exitCode) + " " + first + "\n";
    };
    for (int level = 0; level < 10; ++level) {
        const auto left = [&](std::uint64_t needs) -> std::uint64_t {
            if (level < 3) return static_cast<std::uint64_t>(level) * 12 * 1024;
            return needs * static_cast<std::uint64_t>(level - 2) / 8;
        };
        {
            const std::string what = "resume with " + std::to_string(left(resumeBytes)) +
                                     " bytes free (level " + std::to_string(level) + ")";
            SCOPED_TRACE(what);
            reset();
            disk.LeaveFree(left(resumeBytes));
            const replaytest::Command c = replaytest::RunNigori(resume, log);
            tally(what, c);
            ExpectCleanEnd(c, disk.path, what);
            EXPECT_EQ(TmpFiles(disk.path), std::vector<std::string>{}) << what;
            EXPECT_EQ(CutCsvFiles(disk.path), std::vector<std::string>{}) << what;
            ExpectNothingLost(finished, Files(a), what);
            ExpectReadableCheckpoint(a, log, what);
        }
        {
            // A new run (even levels) or a branch of the finished run (odd) beside it.
            const fs::path b = disk.path / "b";
            std::vector<std::string> args = fresh;
            if (level % 2 == 1) {
                args = {"branch", NewestCheckpoint(pristine), "-o", b.string(), "--until", "0.1",
                        "-q"};
            }
            const std::string what = args[0] + " with " + std::to_string(left(freshBytes)) +
                                     " bytes free (level " + std::to_string(level) + ")";
            SCOPED_TRACE(what);
            reset();
            disk.LeaveFree(left(freshBytes));
            const replaytest::Command c = replaytest::RunNigori(args, log);
            tally(what, c);
            ExpectCleanEnd(c, disk.path, what);
            EXPECT_EQ(TmpFiles(disk.path), std::vector<std::string>{}) << what;
            EXPECT_EQ(CutCsvFiles(disk.path), std::vector<std::string>{}) << what;
            EXPECT_EQ(Files(a), finished) << what << ": the finished run beside it changed";
            // What it finished of its own stays readable.
            if (c.exitCode == 0 || !NewestCheckpoint(b).empty())
                ExpectReadableCheckpoint(b, log, what);
        }
        {
            // Frames and a movie, or (odd levels from 3) the movie alone.
            const bool alone = level >= 3 && level % 2 == 1;
            const std::uint64_t free = left(alone ? movieBytes : renderBytes);
            const std::string what = std::string(alone ? "render --movie" : "render") + " with " +
                                     std::to_string(free) + " bytes free (level " +
                                     std::to_string(level) + ")";
            SCOPED_TRACE(what);
            reset();
            disk.LeaveFree(free);
            const replaytest::Command c = replaytest::RunNigori(alone ? movieOnly : render, log);
            tally(what, c);
            ExpectCleanEnd(c, disk.path, what);
            EXPECT_EQ(TmpFiles(disk.path), std::vector<std::string>{}) << what;
            // The frames it did write are whole: each ends with the PNG's IEND chunk.
            std::error_code ec;
            for (const auto& e : fs::directory_iterator(png, ec)) {
                const std::string bytes = ReadFile(e.path());
                EXPECT_TRUE(EndsWith(bytes, std::string("IEND\xae\x42\x60\x82", 8)))
                    << what << ": " << e.path() << " is cut (" << bytes.size() << " bytes)";
            }
            // A movie is there only when it is whole (ffmpeg exited 0 with a cut one).
            EXPECT_EQ(fs::exists(movie), c.exitCode == 0) << what;
            if (fs::exists(movie)) {
                const std::string probe =
                    "ffprobe -v error '" + movie.string() + "' > /dev/null 2>&1";
                EXPECT_EQ(std::system(probe.c_str()), 0) << what << ": ffprobe cannot read it";
            }
        }
        if (level % 3 == 0) {
            const std::string what = "report with " + std::to_string(left(reportBytes)) +
                                     " bytes free (level " + std::to_string(level) + ")";
            SCOPED_TRACE(what);
            reset();
            disk.LeaveFree(left(reportBytes));
            const replaytest::Command c = replaytest::RunNigori(report, log);
            tally(what, c);
            ExpectCleanEnd(c, disk.path, what);
            EXPECT_FALSE(Contains(c.output, "Traceback")) << what << ":\n" << c.output;
            EXPECT_EQ(TmpFiles(disk.path), std::vector<std::string>{}) << what;
            // No helper file (the script, resolved settings) and no half-written report.
            std::error_code ec;
            for (const auto& e : fs::directory_iterator(reportDir, ec))
                EXPECT_NE(e.path().filename().string()[0], '.') << what << ": " << e.path();
            EXPECT_FALSE(fs::exists(reportDir / "report.md")) << what;
        }
    }
    // Every level short of what a command needs is a write error somewhere (the lock, the CSVs,
    // a field file or its index, a frame, a checkpoint); none may pass silently.
    EXPECT_EQ(failed, 34) << outcomes;
    EXPECT_EQ(succeeded, 0) << outcomes;
}

}  // namespace
}  // namespace nigori

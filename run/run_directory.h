#pragma once
/// The layout of a run directory, the OUT of `nigori run`, `resume`, `branch` and of the
/// shell's `save`: every path of it is named here and nowhere else.
///
///   case.resolved.toml   lineage.toml   run.log   diagnostics.csv   energy.csv   front.csv
///   deposit.csv
///   fields/fields_<step, 8 digits>.h5 + fields/fields.xmf
///   checkpoints/checkpoint_<step, 10 digits>.ckpt   (file names sort in step = time order)
///   frames/frame_NNNNN.png
///   .lock                (RunDirectoryLock: the process writing it, empty when none)
///   .replaced/           (ReplacedRun: an earlier run's files, while an --overwrite run has
///                         no checkpoint yet)
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace nigori {

struct CheckpointFile {
    std::int64_t step = 0;
    std::string path;  ///< dir/name
};

/// "checkpoint_0000001234.ckpt".
std::string CheckpointFileName(std::int64_t step);

/// The checkpoint files in dir, oldest (lowest step) first; none if dir does not exist.
/// Other files (temporaries, *.damaged) are ignored.
std::vector<CheckpointFile> ListCheckpoints(const std::string& dir);

/// Removes the oldest checkpoint files until at most keep remain (keep 0: keep all); returns
/// how many were removed.
int PruneCheckpoints(const std::string& dir, int keep);

/// The directory of a run that holds this checkpoint (OUT for OUT/checkpoints/x.ckpt), or ""
/// if the file is not in a checkpoints/ folder.
std::string RunDirectoryOf(const std::string& checkpointPath);

/// The paths of one run directory.
class RunDirectory {
  public:
    explicit RunDirectory(std::filesystem::path root_) : root(std::move(root_)) {}
    const std::filesystem::path& Root() const { return root; }
    std::filesystem::path Fields() const { return root / "fields"; }
    std::filesystem::path Checkpoints() const { return root / "checkpoints"; }
    std::filesystem::path Frames() const { return root / "frames"; }
    std::filesystem::path Log() const { return root / "run.log"; }
    std::filesystem::path Diagnostics() const { return root / "diagnostics.csv"; }
    std::filesystem::path Energy() const { return root / "energy.csv"; }
    std::filesystem::path Front() const { return root / "front.csv"; }
    std::filesystem::path Deposit() const { return root / "deposit.csv"; }
    std::filesystem::path Resolved() const { return root / "case.resolved.toml"; }
    std::filesystem::path CheckpointPath(std::int64_t step) const {
        return Checkpoints() / CheckpointFileName(step);
    }
    std::vector<CheckpointFile> ListCheckpoints() const;

    /// Creates the directory with fields/ and checkpoints/. Throws on an I/O error.
    void Create() const;

    /// Removes the temporaries (*.tmp) a killed run left in OUT, fields/, checkpoints/ and
    /// frames/; returns how many. Call it holding the lock.
    int RemoveTemporaries() const;
    /// "OUT/.replaced": where `nigori run --overwrite` keeps the earlier run (ReplacedRun).
    std::filesystem::path Replaced() const { return root / ".replaced"; }

    /// Whether path does not exist or is an empty directory (a new run directory).
    static bool IsNewOrEmpty(const std::filesystem::path& path);
    /// Whether path holds files of a run: a file other than .lock, in any folder but
    /// .replaced (empty folders do not count).
    static bool HoldsRun(const std::filesystem::path& path);

  private:
    std::filesystem::path root;
};

/// An advisory lock on a run directory, held while alive, so that one process at a time writes
/// it: OUT/.lock, locked with flock(2) and holding the holder's pid, host and start time. The
/// kernel releases the lock when the process ends, however it ends; a lock file whose holder
/// is gone (killed) is taken over, with a note.
class RunDirectoryLock {
  public:
    /// Creates the directory if needed and takes the lock. Throws std::runtime_error naming
    /// the holder if another process holds it, or on an I/O error.
    explicit RunDirectoryLock(const RunDirectory& dir);
    ~RunDirectoryLock();
    RunDirectoryLock(const RunDirectoryLock&) = delete;
    RunDirectoryLock& operator=(const RunDirectoryLock&) = delete;
    /// "the lock of pid 123 on host h (since ...) was left by a process that ended; taken
    /// over", or "" when the lock was free.
    const std::string& TakenOver() const { return takenOver; }
    /// The message a lock would throw because another process holds it, or "" when it is
    /// free (or OUT has no lock file); changes nothing.
    static std::string Busy(const RunDirectory& dir);
    /// "OUT/.lock".
    static std::filesystem::path PathOf(const RunDirectory& dir) { return dir.Root() / ".lock"; }

  private:
    int fd = -1;
    std::string takenOver;
};

/// `nigori run --overwrite`: nothing already written is removed before the new run has
/// produced its first checkpoint. The earlier run's entries are moved into OUT/.replaced/
/// (a rename each: no copy); Discard removes them once the new run has a checkpoint; if the
/// new run ends without one (a failure at step 0, an exception), Restore (also the destructor)
/// removes the new run's files and moves the earlier ones back. A .replaced/ left by a killed
/// process is taken as the earlier run when OUT has no checkpoint, else removed as stale.
/// Construct it while holding the directory's lock.
class ReplacedRun {
  public:
    /// Moves the earlier run aside. Throws std::runtime_error on an I/O error (after putting
    /// back what was moved).
    explicit ReplacedRun(const RunDirectory& dir);
    ~ReplacedRun();
    ReplacedRun(const ReplacedRun&) = delete;
    ReplacedRun& operator=(const ReplacedRun&) = delete;
    /// The new run has its first checkpoint: the earlier run's files are removed.
    void Discard();
    /// The new run ended without a checkpoint: its files go, the earlier ones come back.
    /// Returns false (with a message in Note) if that failed; the earlier files then stay in
    /// OUT/.replaced.
    bool Restore();
    /// Whether Discard or Restore has run.
    bool Done() const { return done; }
    /// What was done to the directory, for the log ("" for nothing).
    const std::string& Note() const { return note; }

  private:
    RunDirectory dir;
    bool done = false;
    std::string note;
};

/// Writes a whole text file atomically (a temporary file renamed over it; removed if the write
/// fails, so the old file stays). Throws std::runtime_error naming the file if it cannot.
void WriteTextFile(const std::filesystem::path& path, const std::string& text);

}  // namespace nigori

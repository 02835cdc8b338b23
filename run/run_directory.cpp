#include "run/run_directory.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>

#include "io/text_file.h"

namespace nigori {

namespace fs = std::filesystem;

namespace {

/// The step of "checkpoint_<10 to 18 digits>.ckpt" (with suffix appended), else nullopt.
std::optional<std::int64_t> StepOf(const std::string& name, const std::string& suffix) {
    const std::string prefix = "checkpoint_";
    const std::string ending = ".ckpt" + suffix;
    if (name.size() < prefix.size() + ending.size() || name.rfind(prefix, 0) != 0 ||
        name.compare(name.size() - ending.size(), ending.size(), ending) != 0) {
        return std::nullopt;
    }
    const std::string digits =
        name.substr(prefix.size(), name.size() - prefix.size() - ending.size());
    if (digits.size() < 10 || digits.size() > 18 ||
        !std::all_of(digits.begin(), digits.end(),
                     [](char ch) { return ch >= '0' && ch <= '9'; })) {
        return std::nullopt;
    }
    return std::stoll(digits);
}

}  // namespace

std::string CheckpointFileName(std::int64_t step) {
    return fmt::format("checkpoint_{:010d}.ckpt", step);
}

std::vector<CheckpointFile> ListCheckpoints(const std::string& dir) {
    std::vector<CheckpointFile> files;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return files;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        const auto step = StepOf(entry.path().filename().string(), "");
        if (step && entry.is_regular_file(ec)) files.push_back({*step, entry.path().string()});
    }
    std::sort(files.begin(), files.end(), [](const CheckpointFile& a, const CheckpointFile& b) {
        return a.step < b.step || (a.step == b.step && a.path < b.path);
    });
    return files;
}

int PruneCheckpoints(const std::string& dir, int keep) {
    if (keep <= 0) return 0;
    const auto files = ListCheckpoints(dir);
    int removed = 0;
    for (std::size_t i = 0; i + static_cast<std::size_t>(keep) < files.size(); ++i) {
        fs::remove(files[i].path);
        ++removed;
    }
    return removed;
}

std::string RunDirectoryOf(const std::string& checkpointPath) {
    const fs::path folder = fs::path(checkpointPath).parent_path();
    if (folder.filename() != "checkpoints") return "";
    const fs::path run = folder.parent_path();
    return run.empty() ? "." : run.string();
}

std::vector<CheckpointFile> RunDirectory::ListCheckpoints() const {
    return nigori::ListCheckpoints(Checkpoints().string());
}

void RunDirectory::Create() const {
    fs::create_directories(Fields());
    fs::create_directories(Checkpoints());
}

int RunDirectory::RemoveTemporaries() const {
    int removed = 0;
    for (const fs::path& folder : {Root(), Fields(), Checkpoints(), Frames()}) {
        std::error_code ec;
        for (const auto& entry : fs::directory_iterator(folder, ec)) {
            if (entry.is_regular_file(ec) && entry.path().extension() == ".tmp" &&
                fs::remove(entry.path(), ec))
                ++removed;
        }
    }
    return removed;
}

bool RunDirectory::IsNewOrEmpty(const fs::path& path) {
    std::error_code ec;
    return !fs::exists(path, ec) || (fs::is_directory(path, ec) && fs::is_empty(path, ec));
}

bool RunDirectory::HoldsRun(const fs::path& path) {
    std::error_code ec;
    if (!fs::is_directory(path, ec)) return fs::exists(path, ec);
    const RunDirectory dir(path);
    auto it = fs::recursive_directory_iterator(path, ec);
    for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        const fs::path& p = it->path();
        if (it.depth() == 0 && p == dir.Replaced()) {
            it.disable_recursion_pending();
            continue;
        }
        if (it.depth() == 0 && p == RunDirectoryLock::PathOf(dir)) continue;
        if (!it->is_directory(ec)) return true;
    }
    return false;
}

namespace {

/// The top-level entries of OUT that belong to a run (all but .lock and .replaced).
std::vector<fs::path> RunEntries(const RunDirectory& dir) {
    std::vector<fs::path> entries;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir.Root(), ec)) {
        const fs::path& p = entry.path();
        if (p != dir.Replaced() && p != RunDirectoryLock::PathOf(dir)) entries.push_back(p);
    }
    if (ec)
        throw std::runtime_error(
            fmt::format("cannot list {}: {}", dir.Root().string(), ec.message()));
    std::sort(entries.begin(), entries.end());
    return entries;
}

/// Moves every entry of from into to (which exists); throws on the first failure.
void MoveEntries(const std::vector<fs::path>& entries, const fs::path& to) {
    for (const fs::path& p : entries) {
        std::error_code ec;
        fs::rename(p, to / p.filename(), ec);
        if (ec)
            throw std::runtime_error(
                fmt::format("cannot move {} to {}: {}", p.string(), to.string(), ec.message()));
    }
}

std::vector<fs::path> EntriesOf(const fs::path& folder) {
    std::vector<fs::path> entries;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(folder, ec)) entries.push_back(entry.path());
    std::sort(entries.begin(), entries.end());
    return entries;
}

}  // namespace

ReplacedRun::ReplacedRun(const RunDirectory& dir_) : dir(dir_) {
    std::error_code ec;
    const fs::path aside = dir.Replaced();
    if (fs::exists(aside, ec)) {
        // Left by an --overwrite run that was killed: before its first checkpoint, the
        // folder is the earlier run (keep it, drop the partial new files); after, it is stale.
        if (dir.ListCheckpoints().empty()) {
            for (const fs::path& p : RunEntries(dir)) fs::remove_all(p);
            note = fmt::format(
                "{} holds the files of the run before an --overwrite run that ended before its "
                "first checkpoint; the partial files of that run were removed and the earlier "
                "run is kept there until this one has a checkpoint",
                aside.string());
            return;
        }
        fs::remove_all(aside);
    }
    const std::vector<fs::path> entries = RunEntries(dir);
    fs::create_directory(aside);
    try {
        MoveEntries(entries, aside);
    } catch (...) {
        for (const fs::path& p : EntriesOf(aside)) fs::rename(p, dir.Root() / p.filename(), ec);
        fs::remove(aside, ec);
        throw;
    }
    note = fmt::format(
        "--overwrite: the earlier run's files are kept in {} until this run has written its "
        "first checkpoint",
        aside.string());
}

ReplacedRun::~ReplacedRun() {
    if (!done) Restore();
}

void ReplacedRun::Discard() {
    if (done) return;
    done = true;
    std::error_code ec;
    fs::remove_all(dir.Replaced(), ec);
    note = ec ? fmt::format("cannot remove {}: {}", dir.Replaced().string(), ec.message()) : "";
}

bool ReplacedRun::Restore() {
    if (done) return true;
    done = true;
    try {
        for (const fs::path& p : RunEntries(dir)) fs::remove_all(p);
        MoveEntries(EntriesOf(dir.Replaced()), dir.Root());
        fs::remove(dir.Replaced());
    } catch (const std::exception& e) {
        note =
            fmt::format("{}; the earlier run's files are in {}", e.what(), dir.Replaced().string());
        return false;
    }
    note = fmt::format(
        "the run ended before its first checkpoint, so the earlier run in {} was put back "
        "(--overwrite replaces it only once the new run has a checkpoint)",
        dir.Root().string());
    return true;
}

void WriteTextFile(const fs::path& path, const std::string& text) {
    WriteFileAtomically(path, text);  // a full disk leaves the file as it was
}

namespace {

/// What a lock file says of its holder, on one line ("" for an empty file).
std::string Holder(int fd) {
    std::string text(512, '\0');
    const ssize_t got = pread(fd, text.data(), text.size(), 0);
    text.resize(got > 0 ? static_cast<std::size_t>(got) : 0);
    while (!text.empty() && (text.back() == '\n' || text.back() == '\0')) text.pop_back();
    for (char& ch : text)
        if (ch == '\n') ch = ' ';
    return text;
}

std::string HostName() {
    char host[256] = {};
    if (gethostname(host, sizeof host - 1) != 0) return "unknown";
    return host;
}

std::string UtcText() {
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&now, &tm);
    char text[32];
    std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return text;
}

std::string InUse(const RunDirectory& dir, const std::string& holder) {
    return fmt::format(
        "{} is in use by another nigori ({}); wait for it to end, or write to another "
        "directory (nothing was changed)",
        dir.Root().string(), holder.empty() ? "holder unknown" : holder);
}

}  // namespace

std::string RunDirectoryLock::Busy(const RunDirectory& dir) {
    const fs::path path = PathOf(dir);
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return "";
    std::string busy;
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        if (errno == EWOULDBLOCK) busy = InUse(dir, Holder(fd));
    } else {
        flock(fd, LOCK_UN);
    }
    ::close(fd);
    return busy;
}

RunDirectoryLock::RunDirectoryLock(const RunDirectory& dir) {
    fs::create_directories(dir.Root());
    const fs::path path = PathOf(dir);
    fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
        throw std::runtime_error(
            fmt::format("cannot open the lock file {}: {}", path.string(), std::strerror(errno)));
    if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        const std::string holder = Holder(fd);
        ::close(fd);
        fd = -1;
        if (err == EWOULDBLOCK) throw std::runtime_error(InUse(dir, holder));
        throw std::runtime_error(
            fmt::format("cannot lock {}: {}", path.string(), std::strerror(err)));
    }
    if (const std::string stale = Holder(fd); !stale.empty())
        takenOver = fmt::format(
            "the lock of {} was left by a process that ended without releasing it; taken over",
            stale);
    const std::string me =
        fmt::format("pid {} on host {} since {}\n", getpid(), HostName(), UtcText());
    if (ftruncate(fd, 0) != 0 ||
        pwrite(fd, me.data(), me.size(), 0) != static_cast<ssize_t>(me.size())) {
        const int err = errno;
        ::close(fd);
        fd = -1;
        throw std::runtime_error(
            fmt::format("cannot write the lock file {}: {}", path.string(), std::strerror(err)));
    }
}

RunDirectoryLock::~RunDirectoryLock() {
    if (fd < 0) return;
    // An empty file is a lock released in order (the file stays: removing it would let two
    // processes lock two different files).
    (void)!ftruncate(fd, 0);
    ::close(fd);
}

}  // namespace nigori

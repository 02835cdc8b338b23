#include "render/movie_writer.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <vector>

extern char** environ;

namespace nigori::render {

namespace {

constexpr const char* FfmpegMissing =
    "ffmpeg not found on PATH: movies need the Debian package ffmpeg "
    "(apt-get install ffmpeg, or tools/install-deps)";

/// SIGPIPE ignored while alive: a write to a pipe whose reader died fails with EPIPE instead of
/// ending the process.
class IgnoreSigpipe {
  public:
    IgnoreSigpipe() {
        struct sigaction ignore {};
        ignore.sa_handler = SIG_IGN;
        sigemptyset(&ignore.sa_mask);
        sigaction(SIGPIPE, &ignore, &previous);
    }
    ~IgnoreSigpipe() { sigaction(SIGPIPE, &previous, nullptr); }
    IgnoreSigpipe(const IgnoreSigpipe&) = delete;
    IgnoreSigpipe& operator=(const IgnoreSigpipe&) = delete;

  private:
    struct sigaction previous {};
};

/// The last lines of what ffmpeg wrote to its standard error.
std::string ReadTail(int fd) {
    std::string text;
    if (fd < 0) return text;
    lseek(fd, 0, SEEK_SET);
    char buffer[4096];
    ssize_t n;
    while ((n = read(fd, buffer, sizeof buffer)) > 0)
        text.append(buffer, static_cast<std::size_t>(n));
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
    if (text.size() > 2000) text = "..." + text.substr(text.size() - 2000);
    return text;
}

/// "" if the file at path is a whole MP4: top-level boxes that end exactly at its end, among
/// them "moov" (the index, written last); else what is wrong. ffmpeg can exit 0 with a file cut
/// short by a full disk.
std::string Mp4Problem(const std::string& path) {
    const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return std::string("cannot read it back: ") + std::strerror(errno);
    const off_t size = lseek(fd, 0, SEEK_END);
    off_t at = 0;
    bool index = false;
    std::string problem;
    while (problem.empty() && at < size) {
        unsigned char head[16];
        if (pread(fd, head, 8, at) != 8) {
            problem = fmt::format("it ends inside a box header at byte {}", at);
            break;
        }
        std::uint64_t box = 0;
        for (int k = 0; k < 4; ++k) box = box << 8 | head[k];
        const std::string type(reinterpret_cast<const char*>(head + 4), 4);
        if (box == 1) {
            if (pread(fd, head + 8, 8, at + 8) != 8) {
                problem = fmt::format("it ends inside a box header at byte {}", at);
                break;
            }
            box = 0;
            for (int k = 8; k < 16; ++k) box = box << 8 | head[k];
        } else if (box == 0) {
            box = static_cast<std::uint64_t>(size - at);  // to the end of the file
        }
        if (box < 8 || box > static_cast<std::uint64_t>(size - at)) {
            problem =
                fmt::format("its '{}' box at byte {} runs past its end ({} bytes)", type, at, size);
            break;
        }
        if (type == "moov") index = true;
        at += static_cast<off_t>(box);
    }
    close(fd);
    if (problem.empty() && !index) problem = "it has no index ('moov' box)";
    return problem;
}

}  // namespace

std::string FindFfmpeg() {
    const char* path = std::getenv("PATH");
    std::string dirs = path != nullptr ? path : "/usr/bin:/bin";
    std::size_t start = 0;
    while (start <= dirs.size()) {
        const std::size_t end = std::min(dirs.find(':', start), dirs.size());
        const std::string dir = dirs.substr(start, end - start);
        const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/ffmpeg";
        if (access(candidate.c_str(), X_OK) == 0) return candidate;
        start = end + 1;
    }
    return "";
}

MovieWriter::MovieWriter(const std::string& path_, int width_, int height_, double fps)
    : path(path_), tmpPath(path_ + ".tmp"), width(width_), height(height_) {
    if (width <= 0 || height <= 0 || width % 2 != 0 || height % 2 != 0) {
        throw std::invalid_argument(fmt::format(
            "movie frames must have even sizes (H.264 in yuv420p), not {}x{}", width, height));
    }
    if (!(fps > 0)) throw std::invalid_argument("movie frame rate must be > 0");
    const std::string ffmpeg = FindFfmpeg();
    if (ffmpeg.empty()) throw std::runtime_error(FfmpegMissing);

    // ffmpeg's messages go to a temporary file, read back if it fails.
    char errorName[] = "/tmp/nigori_ffmpeg_XXXXXX";
    errorFd = mkstemp(errorName);
    if (errorFd >= 0) {
        unlink(errorName);
        fcntl(errorFd, F_SETFD, FD_CLOEXEC);
    }
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) {
        throw std::runtime_error(std::string("cannot make a pipe for ffmpeg: ") +
                                 std::strerror(errno));
    }
    const std::vector<std::string> args = {ffmpeg,
                                           "-hide_banner",
                                           "-loglevel",
                                           "error",
                                           "-y",
                                           "-f",
                                           "rawvideo",
                                           "-pix_fmt",
                                           "rgba",
                                           "-s",
                                           fmt::format("{}x{}", width, height),
                                           "-framerate",
                                           fmt::format("{:g}", fps),
                                           "-i",
                                           "-",
                                           "-an",
                                           "-c:v",
                                           "libx264",
                                           "-preset",
                                           "veryfast",
                                           "-crf",
                                           "18",
                                           "-pix_fmt",
                                           "yuv420p",
                                           "-movflags",
                                           "+faststart",
                                           "-f",
                                           "mp4",
                                           tmpPath};
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);
    if (errorFd >= 0) posix_spawn_file_actions_adddup2(&actions, errorFd, STDERR_FILENO);
    // ffmpeg starts with no signal blocked: a caller that blocks SIGTERM for a signal thread
    // (nigori serve) would otherwise pass that on, and the kill of an unfinished movie would
    // not reach it.
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t none;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&attr, &none);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
    const int rc = posix_spawn(&child, ffmpeg.c_str(), &actions, &attr, argv.data(), environ);
    posix_spawnattr_destroy(&attr);
    posix_spawn_file_actions_destroy(&actions);
    close(fds[0]);
    if (rc != 0) {
        close(fds[1]);
        if (errorFd >= 0) close(errorFd);
        throw std::runtime_error(fmt::format("cannot start {}: {}", ffmpeg, std::strerror(rc)));
    }
    pipeFd = fds[1];
}

MovieWriter::~MovieWriter() {
    // Not closed: the command failed before its last frame. ffmpeg is stopped and waited for,
    // and the unfinished movie is not left behind (nor renamed to path).
    if (pipeFd >= 0) close(pipeFd);
    if (child > 0) {
        kill(child, SIGTERM);
        while (waitpid(child, nullptr, 0) < 0 && errno == EINTR) {
        }
    }
    unlink(tmpPath.c_str());
    if (errorFd >= 0) close(errorFd);
}

std::string MovieWriter::Failure(const std::string& what) {
    if (pipeFd >= 0) close(pipeFd);
    pipeFd = -1;
    int status = 0;
    if (child > 0) waitpid(child, &status, 0);
    child = -1;
    unlink(tmpPath.c_str());
    const std::string tail = ReadTail(errorFd);
    return fmt::format("ffmpeg could not write {}: {}{}{}", path, what, tail.empty() ? "" : "\n",
                       tail);
}

void MovieWriter::Add(const Image& frame) {
    if (frame.width != width || frame.height != height) {
        throw std::invalid_argument(fmt::format("movie frame {}x{} is not the movie's size {}x{}",
                                                frame.width, frame.height, width, height));
    }
    if (pipeFd < 0) throw std::runtime_error("movie " + path + " is closed");
    IgnoreSigpipe guard;
    const auto* data = frame.rgba.data();
    std::size_t left = frame.rgba.size();
    while (left > 0) {
        const ssize_t n = write(pipeFd, data, left);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) throw std::runtime_error(Failure("ffmpeg stopped reading frames"));
        data += n;
        left -= static_cast<std::size_t>(n);
    }
    ++frames;
}

void MovieWriter::Close() {
    if (child <= 0) return;
    close(pipeFd);
    pipeFd = -1;
    int status = 0;
    while (waitpid(child, &status, 0) < 0 && errno == EINTR) {
    }
    child = -1;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        unlink(tmpPath.c_str());
        const std::string tail = ReadTail(errorFd);
        throw std::runtime_error(
            fmt::format("ffmpeg could not write {} ({}){}{}", path,
                        WIFEXITED(status) ? fmt::format("exit status {}", WEXITSTATUS(status))
                                          : std::string("killed"),
                        tail.empty() ? "" : ":\n", tail));
    }
    // Written under a temporary name, checked whole, then renamed: a full disk leaves neither a
    // cut movie nor the temporary file, and an earlier movie of that name stays as it was.
    if (const std::string problem = Mp4Problem(tmpPath); !problem.empty()) {
        unlink(tmpPath.c_str());
        const std::string tail = ReadTail(errorFd);
        throw std::runtime_error(fmt::format("ffmpeg could not write {}: {} (a full disk?){}{}",
                                             path, problem, tail.empty() ? "" : ":\n", tail));
    }
    if (rename(tmpPath.c_str(), path.c_str()) != 0) {
        const int err = errno;
        unlink(tmpPath.c_str());
        throw std::runtime_error(
            fmt::format("cannot rename {} to {}: {}", tmpPath, path, std::strerror(err)));
    }
}

}  // namespace nigori::render

#pragma once
/// H.264 MP4 movies: raw RGBA frames piped to ffmpeg (Debian package ffmpeg), which encodes
/// them with libx264 into yuv420p, the pixel format every player reads.
#include <sys/types.h>

#include <string>

#include "render/image.h"

namespace nigori::render {

/// The ffmpeg executable on PATH; "" if there is none.
std::string FindFfmpeg();

/// yuv420p needs even frame sizes: n rounded up to the next even number.
inline int EvenSize(int n) { return n + (n & 1); }

class MovieWriter {
  public:
    /// Starts ffmpeg writing path (overwritten when the movie is whole; until then it writes
    /// path + ".tmp") at fps frames per second. Throws
    /// std::invalid_argument for an odd or non-positive size or fps <= 0, and
    /// std::runtime_error if ffmpeg is missing (naming the package) or does not start.
    MovieWriter(const std::string& path, int width, int height, double fps);
    /// If Close() was not called: stops ffmpeg, waits for it and removes the unfinished movie
    /// (path is left as it was).
    ~MovieWriter();
    MovieWriter(const MovieWriter&) = delete;
    MovieWriter& operator=(const MovieWriter&) = delete;

    /// Append a frame of the movie's size. Throws std::invalid_argument for another size and
    /// std::runtime_error if ffmpeg has stopped (with its message).
    void Add(const Image& frame);
    /// Finish the file: ffmpeg's, checked whole (top-level MP4 boxes to its end, with the
    /// index), renamed to path. Throws std::runtime_error if ffmpeg failed (with its message) or
    /// the file is cut short (ffmpeg can exit 0 on a full disk); the temporary file is removed.
    void Close();

    int Frames() const { return frames; }

  private:
    std::string Failure(const std::string& what);

    std::string path;
    std::string tmpPath;  ///< what ffmpeg writes, renamed to path when whole
    int width = 0, height = 0;
    int frames = 0;
    int pipeFd = -1;   ///< ffmpeg's standard input
    int errorFd = -1;  ///< ffmpeg's standard error (a temporary file)
    pid_t child = -1;
};

}  // namespace nigori::render

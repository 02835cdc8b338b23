#pragma once
/// The frames of a served session, for a movie of a branch: at every output.frame_every of a
/// branch's case (output.field_every where the case draws no frames), the session's thread hands
/// a copy of the particles here, and this thread draws it as `nigori run` draws its frames
/// (io/frame_writer.h) into DIR/frames/BRANCH/frame_NNNNN.png. Movie() encodes a branch's
/// frames into DIR/movies/BRANCH.mp4 (ffmpeg).
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "case/case.h"
#include "serve/source.h"

namespace nigori {
class FrameWriter;
}

namespace nigori::serve {

/// The time between two recorded frames of a case (s): output.frame_every, else
/// output.field_every; 0 where the case has neither.
double FrameInterval(const Case& c);

class FrameRecorder {
  public:
    /// Frames go below dir (created).
    explicit FrameRecorder(std::string dir, std::size_t maxWaiting = 64);
    ~FrameRecorder();
    FrameRecorder(const FrameRecorder&) = delete;
    FrameRecorder& operator=(const FrameRecorder&) = delete;

    /// Queues the moment of a branch of case c (drawn in turn; dropped when maxWaiting frames
    /// wait already). A moment earlier than the branch's last one starts its frames again
    /// from there (a restore).
    void Add(const Case& c, std::shared_ptr<const Moment> moment);

    /// Waits for the frames queued so far, then encodes the branch's into a movie at fps;
    /// returns the MP4 file's bytes. Throws Refused(404) when the branch has no frames,
    /// std::runtime_error when ffmpeg fails.
    std::string Movie(const std::string& branch, double fps);

    /// Waits until the frames queued before the call are drawn (or dropped at stop).
    void Flush();

    /// Frames drawn so far, dropped, and the wall time drawing took (s).
    int Drawn() const;
    int Dropped() const;

    const std::string& Directory() const { return dir; }

  private:
    void Work();

    struct Job {
        Case c;
        std::shared_ptr<const Moment> moment;
    };
    std::string dir;
    std::size_t maxWaiting;
    mutable std::mutex m;
    std::condition_variable wake, idle;
    std::deque<Job> jobs;
    bool busy = false, stop = false;
    int drawn = 0, dropped = 0;
    std::uint64_t queued = 0, finished = 0;  ///< jobs ever queued, and ever done with
    std::uint64_t movies = 0;                ///< movies made (each its own file)
    std::map<std::string, std::unique_ptr<FrameWriter>> writers;  ///< its thread only
    std::map<std::string, double> last;                           ///< its thread only
    std::thread worker;
};

/// Encodes the frame_NNNNN.png files of framesDir, in order, into the movie at path. Throws
/// Refused(404) when there are none.
void EncodeFrames(const std::string& framesDir, const std::string& path, double fps);

}  // namespace nigori::serve

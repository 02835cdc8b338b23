#pragma once
/// Frames for `nigori serve`: one thread owns the OSMesa renderer (an OpenGL context belongs to
/// one thread) and draws the requests of every client in turn, while the simulation steps on.
/// The thread (and llvmpipe's threads, which it starts) runs at nice 10, so on a machine whose
/// cores the simulation keeps busy the frames take the time it leaves rather than the time of
/// its steps. A request for the moment and options of the last frame gets that frame again.
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "render/frame_renderer.h"
#include "serve/source.h"

namespace nigori::serve {

struct RenderedFrame {
    std::string png;                 ///< the PNG file's bytes
    render::FrameGeometry geometry;  ///< where the plot, view and colour bar are
    int width = 0, height = 0;       ///< px
    double drawSeconds = 0;          ///< drawing (OSMesa) and reading back
    double pngSeconds = 0;           ///< encoding the PNG
    bool cached = false;             ///< the last frame again: the same moment and options
};

class FrameService {
  public:
    /// maxWaiting: frames waiting at most (Render throws Refused(503) beyond).
    explicit FrameService(std::size_t maxWaiting = 16);
    ~FrameService();
    FrameService(const FrameService&) = delete;
    FrameService& operator=(const FrameService&) = delete;

    /// Draws the moment with the options (spacing and smoothing ratio from the moment when
    /// not given) and encodes it as PNG; waits for it. Throws std::invalid_argument for a bad
    /// option, std::runtime_error if OSMesa cannot draw.
    RenderedFrame Render(const std::shared_ptr<const Moment>& moment, render::FrameOptions options);

  private:
    void Work();

    std::size_t maxWaiting;
    std::mutex m;
    std::condition_variable wake;
    std::deque<std::function<void(render::FrameRenderer*)>> jobs;
    bool stop = false;
    std::string failure;  ///< why the renderer could not start (its thread only)
    std::shared_ptr<const Moment> lastMoment;  ///< its thread only: the last frame's moment,
    std::string lastKey;                       ///< options,
    RenderedFrame last;                        ///< and the frame
    std::thread worker;
};

}  // namespace nigori::serve

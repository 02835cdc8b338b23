#pragma once
/// Frames for `nigori serve`: one thread owns the OSMesa renderer (an OpenGL context belongs to
/// one thread) and draws the requests of every client in turn, while the simulation steps on.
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
    double seconds = 0;              ///< drawing and encoding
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
    std::thread worker;
};

}  // namespace nigori::serve

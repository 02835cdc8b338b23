#pragma once
/// In-run PNG frames (output.frame_every): OUT/frames/frame_NNNNN.png, NNNNN = t / frame_every,
/// rendered headless with render/frame_renderer.h.
#include <cstdint>
#include <memory>
#include <string>

#include "case/case.h"
#include "core/particles.h"

namespace nigori {

namespace render {
class FrameRenderer;
}

class FrameWriter {
  public:
    /// Frames of case c into dir (created). Frames of an earlier run in dir after tStart are
    /// removed (a continued run keeps the ones before, and the one at tStart). Frames are
    /// written under a temporary name and renamed. Throws std::runtime_error if dir cannot be
    /// made or OSMesa cannot start.
    FrameWriter(const Case& c, std::string dir, double tStart);
    ~FrameWriter();
    FrameWriter(const FrameWriter&) = delete;
    FrameWriter& operator=(const FrameWriter&) = delete;

    /// Render p at time t (s) and write it as frame_<round(t / frame_every)>.png. Throws
    /// std::runtime_error if the file cannot be written.
    void Write(const ParticleArrays& p, double t);

    /// File name of frame index k, e.g. "frame_00012.png".
    static std::string FileName(std::int64_t k);
    /// Removes the frame_NNNNN.png files of dir with NNNNN >= first; returns how many.
    static std::size_t RemoveFrom(const std::string& dir, std::int64_t first);

    int Written() const { return written; }
    double Seconds() const { return seconds; }  ///< wall time spent in Write()
    const std::string& Directory() const { return dir; }

  private:
    struct Options;
    std::unique_ptr<Options> options;
    std::unique_ptr<render::FrameRenderer> renderer;
    std::string dir;
    double every = 0;
    int written = 0;
    double seconds = 0;
};

}  // namespace nigori

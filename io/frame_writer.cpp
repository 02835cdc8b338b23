#include "frame_writer.h"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <regex>
#include <stdexcept>

#include "render/frame_renderer.h"
#include "render/png_io.h"

namespace nigori {

namespace fs = std::filesystem;

struct FrameWriter::Options {
    render::FrameOptions frame;
    bool rangeFixed = false;  ///< the automatic concentration range has been taken
    bool viewFixed = false;   ///< the view of the first frame is kept for the run
};

FrameWriter::FrameWriter(const Case& c, std::string dir_, double tStart)
    : options(std::make_unique<Options>()),
      dir(std::move(dir_)),
      every(static_cast<double>(c.output.frameEvery)) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw std::runtime_error(fmt::format("cannot create {}: {}", dir, ec.message()));
    // Frames of an earlier run in this directory after tStart would be stale. The one at
    // tStart is of the state this run starts from: a resumed run keeps it (it does not draw
    // its starting state again), a new run or a branch draws it anew over it.
    RemoveFrom(dir, static_cast<std::int64_t>(std::floor(tStart / every + 1e-6)) + 1);
    render::FrameOptions& f = options->frame;
    f.width = c.output.frameWidth;
    f.height = c.output.frameHeight;
    f.field = c.output.frameField;
    f.spacing = static_cast<double>(c.sim.particles.spacing);
    f.smoothingRatio = static_cast<double>(c.sim.particles.smoothingRatio);
    f.timeDecimals = std::clamp(static_cast<int>(std::ceil(-std::log10(every) - 1e-9)), 1, 6);
    if (!c.output.frameRangeAutomatic) {
        f.range = render::ValueRange{static_cast<double>(c.output.frameRange.x()),
                                     static_cast<double>(c.output.frameRange.y())};
        options->rangeFixed = true;
    }
    renderer = std::make_unique<render::FrameRenderer>();
}

FrameWriter::~FrameWriter() = default;

std::string FrameWriter::FileName(std::int64_t k) { return fmt::format("frame_{:05d}.png", k); }

std::size_t FrameWriter::RemoveFrom(const std::string& dir, std::int64_t first) {
    static const std::regex pattern(R"(frame_(\d{5,})\.png)");
    std::size_t removed = 0;
    for (const auto& entry : fs::directory_iterator(dir)) {
        std::smatch m;
        const std::string name = entry.path().filename().string();
        if (entry.is_regular_file() && std::regex_match(name, m, pattern) &&
            std::stoll(m[1].str()) >= first) {
            fs::remove(entry.path());
            ++removed;
        }
    }
    return removed;
}

void FrameWriter::Write(const ParticleArrays& p, double t) {
    const auto t0 = std::chrono::steady_clock::now();
    Options& o = *options;
    if (!o.viewFixed) {
        o.frame.view = render::FrameRenderer::DefaultView(p, o.frame.spacing);
        o.viewFixed = true;
    }
    // Concentration only falls from its initial largest value as the turbid water mixes, so the
    // range of the first frame that has any serves the whole run, and frames compare.
    if (!o.rangeFixed && o.frame.field == "concentration") {
        const render::ValueRange e =
            render::FieldExtremes(p, render::ExtractField(p, o.frame.field));
        if (e.hi > 0) {
            o.frame.range = render::NiceRange(o.frame.field, e);
            o.rangeFixed = true;
        }
    }
    const render::Image img = renderer->Render(p, t, o.frame);
    const auto k = static_cast<std::int64_t>(std::llround(t / every));
    render::WritePng(img, (fs::path(dir) / FileName(k)).string());
    ++written;
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace nigori

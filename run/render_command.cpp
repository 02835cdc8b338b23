#include "run/render_command.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>

#include "case/case.h"
#include "io/frame_writer.h"
#include "render/movie_writer.h"
#include "render/png_io.h"
#include "run/render_source.h"

namespace nigori {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double Since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool EndsWithPng(const std::string& path) {
    const std::string ext = fs::path(path).extension().string();
    return ext == ".png" || ext == ".PNG";
}

/// Index of the snapshot nearest to time t; warns if asked and it is not close.
std::size_t Nearest(const std::vector<SnapshotRef>& s, double t, double close, bool warn) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < s.size(); ++k)
        if (std::abs(s[k].time - t) < std::abs(s[best].time - t)) best = k;
    if (warn && std::abs(s[best].time - t) > close) {
        fmt::print(stderr, "warning: no snapshot at t = {:g} s; using the nearest, t = {:g} s\n", t,
                   s[best].time);
    }
    return best;
}

/// The most multiples of --every a render walks through.
constexpr double MaxEveryFrames = 1e6;

/// Half the typical interval between snapshots: a time closer than this to one is "at" it.
double Closeness(const std::vector<SnapshotRef>& s) {
    std::vector<double> gaps;
    for (std::size_t k = 1; k < s.size(); ++k) gaps.push_back(s[k].time - s[k - 1].time);
    if (gaps.empty()) return 1e-9;
    std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
    return 0.5 * gaps[gaps.size() / 2] + 1e-12;
}

int Fail(const std::string& message) {
    fmt::print(stderr, "error: {}\n", message);
    return 1;
}

/// Sums over the frames drawn, for the timing summary.
struct RenderTimings {
    render::FrameTimings frames;  ///< s, summed over the frames
    double png = 0;               ///< s, writing PNG files
    int rendered = 0;             ///< frames (a panel figure counts as one)

    void Add(const render::FrameTimings& t) {
        frames.prepare += t.prepare;
        frames.render += t.render;
        frames.interpolate += t.interpolate;
        frames.readback += t.readback;
        frames.decorate += t.decorate;
    }
};

/// What is wrong with the options before SRC is opened; empty if nothing.
std::string OptionProblem(const RenderCommandOptions& opt) {
    if (opt.out.empty() && opt.movie.empty()) {
        return "nothing to write: give -o DEST (frames or a figure) and/or --movie FILE.mp4";
    }
    if (!opt.panels.empty() && (!opt.movie.empty() || !opt.times.empty() || opt.every > 0)) {
        return "--panels makes one figure; it cannot be combined with --movie, --times or --every";
    }
    if (!opt.panels.empty() && opt.out.empty()) return "--panels needs -o DEST";
    if (!opt.times.empty() && opt.every > 0) return "give --times or --every, not both";
    if (std::isnan(opt.every) || std::isinf(opt.every))
        return fmt::format("--every {}: expected a positive time step in seconds", opt.every);
    if (!(opt.fps > 0) || !std::isfinite(opt.fps))
        return fmt::format("--fps {}: expected a positive number of frames per second", opt.fps);
    try {
        render::CheckDrawableField(opt.frame.field);
        render::Colormap::Get(opt.frame.colormap);
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    if (!opt.movie.empty() && render::FindFfmpeg().empty()) {
        return "--movie needs ffmpeg, which is not on PATH: install the Debian package ffmpeg "
               "(apt-get install ffmpeg, or tools/install-deps)";
    }
    return {};
}

/// Indices into all of the snapshots to draw, in order: those nearest to --panels or --times,
/// to the multiples of --every, or every snapshot.
std::vector<std::size_t> PickSnapshots(const std::vector<SnapshotRef>& all,
                                       const RenderCommandOptions& opt) {
    const double close = Closeness(all);
    std::vector<std::size_t> pick;
    const std::vector<double>& wanted = opt.panels.empty() ? opt.times : opt.panels;
    if (!wanted.empty()) {
        // A warning even with --quiet (its help: "only warnings and errors").
        for (const double t : wanted) pick.push_back(Nearest(all, t, close, true));
    } else if (opt.every > 0) {
        // A tiny --every would loop over ~span/every multiples (issue 15 item 2: 1e-12 hung).
        const double multiples = (all.back().time - all.front().time) / opt.every;
        if (!(multiples <= MaxEveryFrames)) {
            throw std::invalid_argument(fmt::format(
                "--every {:g} asks for {:.3g} frames over t = {:g} .. {:g} s, more than {}: give "
                "a larger --every (or none: every snapshot)",
                opt.every, multiples, all.front().time, all.back().time, MaxEveryFrames));
        }
        const double eps = 1e-6 * opt.every;
        for (double k = std::ceil(all.front().time / opt.every - 1e-6);
             k * opt.every <= all.back().time + eps; k += 1) {
            // Multiples between snapshots are expected: no warning.
            const std::size_t i = Nearest(all, k * opt.every, close, false);
            if (pick.empty() || pick.back() != i) pick.push_back(i);
        }
    } else {
        for (std::size_t i = 0; i < all.size(); ++i) pick.push_back(i);
    }
    return pick;
}

/// The frame options of the command completed from SRC and the selection: the case's spacing
/// and smoothing ratio, the time decimals, a panel figure's height from its view, and even
/// sizes for a movie (with a note unless quiet).
render::FrameOptions FrameSettings(const RenderCommandOptions& opt, const RenderSource& src,
                                   const std::vector<std::size_t>& pick) {
    std::vector<double> times;
    for (const std::size_t i : pick) times.push_back(src.snapshots[i].time);
    render::FrameOptions frame = opt.frame;
    if (!(frame.spacing > 0)) frame.spacing = src.spacing;
    if (src.smoothingRatio > 0) frame.smoothingRatio = src.smoothingRatio;
    frame.timeDecimals = TimeDecimals(times);
    if (!opt.panels.empty() && !opt.sizeGiven) frame.height = 0;  // from the view's aspect
    if (!opt.movie.empty()) {
        const int w = render::EvenSize(frame.width), h = render::EvenSize(frame.height);
        if ((w != frame.width || h != frame.height) && !opt.quiet) {
            fmt::print("note: movie frames need even sizes: rendering {}x{} as {}x{}\n",
                       frame.width, frame.height, w, h);
        }
        frame.width = w;
        frame.height = h;
    }
    return frame;
}

/// A colour range and deposit exaggeration shared by every frame, where not given: from the
/// extremes of the field and the thickest deposit over the picked snapshots (more than one).
void ShareRangeAndDepositScale(render::FrameOptions& frame, const std::vector<SnapshotRef>& all,
                               const std::vector<std::size_t>& pick) {
    if (pick.size() <= 1 || (frame.range && frame.depositScale > 0)) return;
    render::ValueRange raw{std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()};
    double thickest = 0;
    for (const std::size_t i : pick) {
        const ParticleArrays p = LoadSnapshot(all[i], {frame.field, "deposit"});
        const render::ValueRange e = render::FieldExtremes(p, render::ExtractField(p, frame.field));
        if (e.hi >= e.lo) {
            raw.lo = std::min(raw.lo, e.lo);
            raw.hi = std::max(raw.hi, e.hi);
        }
        thickest =
            std::max(thickest, render::MaxDepositThickness(p, frame.spacing, frame.porosity));
    }
    if (raw.lo > raw.hi) raw = {0, 0};
    if (!frame.range) frame.range = render::NiceRange(frame.field, raw);
    if (!(frame.depositScale > 0))
        frame.depositScale = render::AutoDepositScale(thickest, frame.spacing);
}

/// A shared spacing, view, colour range and deposit exaggeration for every frame; first is
/// the first picked snapshot.
void ShareFrameSettings(render::FrameOptions& frame, const ParticleArrays& first,
                        const std::vector<SnapshotRef>& all, const std::vector<std::size_t>& pick) {
    if (!(frame.spacing > 0)) frame.spacing = render::EstimateSpacing(first);
    if (frame.view) {
        // A --view that holds no particle of the first frame draws an empty picture: say so.
        const render::ViewBox& v = *frame.view;
        bool any = false;
        for (std::size_t i = 0; i < first.Size() && !any; ++i) {
            const Vec2& x = first.x[i];
            any = first.Type(i) != ParticleType::Retired && x.x() >= v.x0 && x.x() <= v.x1 &&
                  x.y() >= v.y0 && x.y() <= v.y1;
        }
        if (!any)
            fmt::print(stderr,
                       "warning: no particle of t = {:g} s lies in --view {:g},{:g},{:g},{:g}\n",
                       all[pick.front()].time, v.x0, v.x1, v.y0, v.y1);
    }
    if (!frame.view) {
        frame.view = render::FrameRenderer::DefaultView(first, frame.spacing);
        // Along a periodic axis the view is the period (the images only fill its sides).
        const PeriodicImages& im = all[pick.front()].images;
        if (im.x) frame.view->x0 = im.lower.x(), frame.view->x1 = im.upper.x();
        if (im.y) frame.view->y0 = im.lower.y(), frame.view->y1 = im.upper.y();
    }
    ShareRangeAndDepositScale(frame, all, pick);
}

/// Writes img to path (creating its directory), timing it.
void WritePngTimed(const render::Image& img, const fs::path& path, RenderTimings& timings) {
    const auto t0 = Clock::now();
    if (path.has_parent_path()) fs::create_directories(path.parent_path());
    render::WritePng(img, path.string());
    timings.png += Since(t0);
}

/// The --panels figure: the picked snapshots stacked into one PNG. Returns what was written.
std::string DrawPanels(render::FrameRenderer& renderer, const RenderCommandOptions& opt,
                       const std::vector<SnapshotRef>& all, const std::vector<std::size_t>& pick,
                       const std::vector<std::string>& needed, const render::FrameOptions& frame,
                       RenderTimings& timings) {
    std::vector<ParticleArrays> loaded;
    for (const std::size_t i : pick) loaded.push_back(LoadSnapshot(all[i], needed));
    std::vector<render::Snapshot> panels;
    for (std::size_t k = 0; k < pick.size(); ++k) panels.push_back({&loaded[k], all[pick[k]].time});
    const render::Image img = renderer.RenderPanels(panels, frame);
    timings.Add(renderer.Timings());
    timings.rendered = 1;
    const fs::path path =
        EndsWithPng(opt.out) ? fs::path(opt.out) : fs::path(opt.out) / "panels.png";
    WritePngTimed(img, path, timings);
    return fmt::format("{} ({}x{}, {} panel{})", path.string(), img.width, img.height, pick.size(),
                       pick.size() == 1 ? "" : "s");
}

/// One frame per picked snapshot, as PNG files under -o (or the one -o PNG) and/or into the
/// movie, with a progress line each unless quiet; first is the first picked snapshot. Returns
/// what was written.
std::string DrawFrames(render::FrameRenderer& renderer, const RenderCommandOptions& opt,
                       const std::vector<SnapshotRef>& all, const std::vector<std::size_t>& pick,
                       const std::vector<std::string>& needed, const render::FrameOptions& frame,
                       ParticleArrays first, RenderTimings& timings) {
    const bool movie = !opt.movie.empty();
    std::unique_ptr<render::MovieWriter> writer;
    if (movie) {
        const fs::path mp4(opt.movie);
        if (mp4.has_parent_path()) fs::create_directories(mp4.parent_path());
        writer =
            std::make_unique<render::MovieWriter>(opt.movie, frame.width, frame.height, opt.fps);
    }
    const bool pngs = !opt.out.empty();
    const bool onePng = pngs && EndsWithPng(opt.out);
    for (std::size_t k = 0; k < pick.size(); ++k) {
        const SnapshotRef& s = all[pick[k]];
        const ParticleArrays p = k == 0 ? std::move(first) : LoadSnapshot(s, needed);
        const render::Image img = renderer.Render(p, s.time, frame);
        timings.Add(renderer.Timings());
        ++timings.rendered;
        std::string target;
        if (pngs) {
            const fs::path path =
                onePng ? fs::path(opt.out)
                       : fs::path(opt.out) / FrameWriter::FileName(static_cast<std::int64_t>(k));
            WritePngTimed(img, path, timings);
            target = path.string();
        }
        if (writer) writer->Add(img);
        if (!opt.quiet) {
            fmt::print("[{}/{}] t = {:.{}f} s{}{}\n", k + 1, pick.size(), s.time,
                       frame.timeDecimals, target.empty() ? "" : " -> ", target);
        }
    }
    if (writer) writer->Close();
    std::string wroteWhat;
    if (pngs) wroteWhat = onePng ? opt.out : fmt::format("{} frame(s) in {}", pick.size(), opt.out);
    if (pngs && !onePng) {
        // Frames of an earlier, longer render into the same directory would follow this one's
        // (frame_%05d.png for ffmpeg): removed, once this render has written all of its own.
        const std::size_t stale =
            FrameWriter::RemoveFrom(opt.out, static_cast<std::int64_t>(pick.size()));
        if (stale > 0)
            wroteWhat +=
                fmt::format(" (and removed {} later frame(s) of an earlier render)", stale);
    }
    if (movie) {
        wroteWhat +=
            fmt::format("{}{} ({} frames, {}x{}, {:g} fps)", wroteWhat.empty() ? "" : " and movie ",
                        opt.movie, pick.size(), frame.width, frame.height, opt.fps);
    }
    return wroteWhat;
}

/// The closing line: what was written, in how long, and the mean time per frame of each stage.
void PrintTimingSummary(const std::string& wroteWhat, double seconds,
                        const RenderTimings& timings) {
    const double n = std::max(timings.rendered, 1);
    const render::FrameTimings& sum = timings.frames;
    fmt::print(
        "wrote {} in {:.2f} s; per frame: prepare {:.0f} ms, render {:.0f} ms, "
        "interpolate {:.0f} ms, readback {:.0f} ms, decorate {:.0f} ms, PNG {:.0f} ms\n",
        wroteWhat, seconds, 1e3 * sum.prepare / n, 1e3 * sum.render / n, 1e3 * sum.interpolate / n,
        1e3 * sum.readback / n, 1e3 * sum.decorate / n, 1e3 * timings.png / n);
}

}  // namespace

/// Decimals that tell the selected times apart and write each of them as it is (0.25, not
/// 0.2, beside 1.25 and 2.75), at least 1 and at most 6; 2 for one time that needs no more.
int TimeDecimals(const std::vector<double>& times) {
    int exact = 1;
    for (const double t : times) {
        int d = 0;
        const double tol = 1e-9 * std::max(1.0, std::abs(t));
        while (d < 6 && std::abs(t - std::round(t * std::pow(10.0, d)) / std::pow(10.0, d)) > tol)
            ++d;
        exact = std::max(exact, d);
    }
    double gap = std::numeric_limits<double>::infinity();
    for (std::size_t k = 1; k < times.size(); ++k)
        if (times[k] != times[k - 1]) gap = std::min(gap, std::abs(times[k] - times[k - 1]));
    if (!std::isfinite(gap)) return std::clamp(std::max(2, exact), 1, 6);
    const int apart = static_cast<int>(std::ceil(-std::log10(gap) - 1e-9));
    return std::clamp(std::max(apart, exact), 1, 6);
}

std::vector<double> ParseNumberList(const std::string& text, const std::string& option,
                                    std::size_t count, const std::string& expected) {
    std::vector<double> values;
    std::size_t start = 0;
    bool ok = !text.empty();
    while (ok && start <= text.size()) {
        const std::size_t end = std::min(text.find(',', start), text.size());
        std::string item = text.substr(start, end - start);
        item.erase(0, item.find_first_not_of(' '));
        item.erase(item.find_last_not_of(' ') + 1);
        double v = 0;
        const auto r = std::from_chars(item.data(), item.data() + item.size(), v);
        ok = !item.empty() && r.ec == std::errc() && r.ptr == item.data() + item.size() &&
             std::isfinite(v);
        values.push_back(v);
        start = end + 1;
    }
    if (!ok || (count > 0 && values.size() != count)) {
        throw std::invalid_argument(fmt::format(
            "{} expects {}, got '{}'", option,
            expected.empty() ? std::string("comma-separated numbers") : expected, text));
    }
    return values;
}

render::ViewBox ParseView(const std::string& text) {
    const std::string expected =
        "X0,X1,Y0,Y1 in metres with X0 < X1 and Y0 < Y1 (e.g. --view 0,0.3,0,0.15)";
    const std::vector<double> v = ParseNumberList(text, "--view", 4, expected);
    if (!(v[0] < v[1]) || !(v[2] < v[3])) {
        throw std::invalid_argument(fmt::format("--view expects {}, got '{}'", expected, text));
    }
    return {v[0], v[1], v[2], v[3]};
}

render::ValueRange ParseRange(const std::string& text) {
    const std::string expected = "LO,HI with LO < HI, in the field's unit (e.g. --range 0,0.2)";
    const std::vector<double> v = ParseNumberList(text, "--range", 2, expected);
    if (!(v[0] < v[1])) {
        throw std::invalid_argument(fmt::format("--range expects {}, got '{}'", expected, text));
    }
    return {v[0], v[1]};
}

void ParseSize(const std::string& text, int& width, int& height) {
    if (!ParseFrameSize(text, width, height)) {
        throw std::invalid_argument(
            fmt::format("--size expects WxH in pixels, {} (e.g. --size 1600x600), got '{}'",
                        FrameSizeLimits(), text));
    }
}

int RenderCommand(const RenderCommandOptions& opt) {
    const auto started = Clock::now();
    if (const std::string problem = OptionProblem(opt); !problem.empty()) return Fail(problem);
    try {
        const RenderSource src = OpenRenderSource(opt.source);
        const std::vector<SnapshotRef>& all = src.snapshots;
        const std::vector<std::size_t> pick = PickSnapshots(all, opt);
        if (pick.empty()) return Fail("no snapshot selected");
        const bool single = pick.size() == 1 || !opt.panels.empty();
        if (!opt.out.empty() && EndsWithPng(opt.out) && !single) {
            return Fail(
                fmt::format("-o {} is one PNG file, but {} frames are selected; give a "
                            "directory, or one time with --times",
                            opt.out, pick.size()));
        }
        render::FrameOptions frame = FrameSettings(opt, src, pick);
        if (!opt.quiet) {
            fmt::print("{}: {} snapshot(s), t = {:g} .. {:g} s; drawing {} of them ({})\n",
                       src.description, all.size(), all.front().time, all.back().time, pick.size(),
                       frame.field);
        }

        const std::vector<std::string> needed = {frame.field, "deposit", "wall_normal"};
        ParticleArrays first = LoadSnapshot(all[pick.front()], needed);
        ShareFrameSettings(frame, first, all, pick);

        render::FrameRenderer renderer;
        RenderTimings timings;
        const std::string wroteWhat =
            opt.panels.empty()
                ? DrawFrames(renderer, opt, all, pick, needed, frame, std::move(first), timings)
                : DrawPanels(renderer, opt, all, pick, needed, frame, timings);
        if (!opt.quiet) PrintTimingSummary(wroteWhat, Since(started), timings);
    } catch (const std::exception& e) {
        return Fail(e.what());
    }
    return 0;
}

}  // namespace nigori

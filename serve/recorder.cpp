#include "serve/recorder.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>

#include "io/frame_writer.h"
#include "render/movie_writer.h"
#include "render/png_io.h"

namespace nigori::serve {

namespace fs = std::filesystem;

double FrameInterval(const Case& c) {
    if (c.output.frameEvery > 0) return static_cast<double>(c.output.frameEvery);
    return c.output.fieldEvery > 0 ? static_cast<double>(c.output.fieldEvery) : 0.0;
}

FrameRecorder::FrameRecorder(std::string d, std::size_t maxWaiting_)
    : dir(std::move(d)), maxWaiting(maxWaiting_) {
    fs::create_directories(dir);
    worker = std::thread([this] { Work(); });
}

FrameRecorder::~FrameRecorder() {
    {
        std::lock_guard lock(m);
        stop = true;
    }
    wake.notify_all();
    worker.join();
}

void FrameRecorder::Add(const Case& c, std::shared_ptr<const Moment> moment) {
    {
        std::lock_guard lock(m);
        if (jobs.size() >= maxWaiting) {
            ++dropped;
            return;
        }
        jobs.push_back({c, std::move(moment)});
        ++queued;
    }
    wake.notify_all();
}

void FrameRecorder::Work() {
    std::unique_lock lock(m);
    while (true) {
        wake.wait(lock, [&] { return stop || !jobs.empty(); });
        if (stop) {  // the frames still waiting are dropped: the server stops
            finished += jobs.size();
            jobs.clear();
            idle.notify_all();
            break;
        }
        Job job = std::move(jobs.front());
        jobs.pop_front();
        busy = true;
        lock.unlock();
        try {
            const Moment& mo = *job.moment;
            Case c = job.c;
            c.output.frameEvery = static_cast<Real>(FrameInterval(c));
            // A movie's frames need even sizes.
            c.output.frameWidth = render::EvenSize(c.output.frameWidth);
            c.output.frameHeight = render::EvenSize(c.output.frameHeight);
            auto& writer = writers[mo.branch];
            const auto seen = last.find(mo.branch);
            if (!writer || (seen != last.end() && mo.time < seen->second)) {
                // The branch is new, or went back (restore, load): its frames after now go.
                writer.reset();
                writer = std::make_unique<FrameWriter>(
                    c, (fs::path(dir) / "frames" / mo.branch).string(), mo.time);
            }
            writer->Write(mo.particles, mo.time);
            last[mo.branch] = mo.time;
            lock.lock();
            ++drawn;
        } catch (const std::exception& e) {
            fmt::print(stderr, "nigori serve: a frame of the movie was not drawn: {}\n", e.what());
            lock.lock();
        }
        busy = false;
        ++finished;
        idle.notify_all();
    }
}

void FrameRecorder::Flush() {
    std::unique_lock lock(m);
    const std::uint64_t ticket = queued;  // a running session goes on queueing frames
    idle.wait(lock, [&] { return finished >= ticket || stop; });
}

std::string FrameRecorder::Movie(const std::string& branch, double fps) {
    Flush();
    std::uint64_t n = 0;
    {
        std::lock_guard lock(m);
        n = ++movies;
    }
    const fs::path frames = fs::path(dir) / "frames" / branch;
    // Each request its own file: two at once must not write one movie while another reads it.
    const fs::path movie = fs::path(dir) / "movies" / fmt::format("{}-{}.mp4", branch, n);
    fs::create_directories(movie.parent_path());
    EncodeFrames(frames.string(), movie.string(), fps);
    std::ifstream in(movie, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::error_code ec;
    fs::remove(movie, ec);
    return bytes;
}

int FrameRecorder::Drawn() const {
    std::lock_guard lock(m);
    return drawn;
}

int FrameRecorder::Dropped() const {
    std::lock_guard lock(m);
    return dropped;
}

void EncodeFrames(const std::string& framesDir, const std::string& path, double fps) {
    static const std::regex pattern(R"(frame_(\d{5,})\.png)");
    std::vector<std::pair<std::int64_t, fs::path>> files;
    std::error_code ec;
    if (fs::is_directory(framesDir, ec)) {
        for (const auto& e : fs::directory_iterator(framesDir)) {
            std::smatch mt;
            const std::string name = e.path().filename().string();
            if (e.is_regular_file() && std::regex_match(name, mt, pattern))
                files.emplace_back(std::stoll(mt[1].str()), e.path());
        }
    }
    if (files.empty()) {
        throw Refused(404, fmt::format("no frames in {} yet: frames are drawn at every "
                                       "output.frame_every (or output.field_every)",
                                       framesDir));
    }
    std::sort(files.begin(), files.end());
    const render::Image first = render::ReadPng(files.front().second.string());
    render::MovieWriter writer(path, render::EvenSize(first.width), render::EvenSize(first.height),
                               fps);
    for (const auto& [k, file] : files) {
        const render::Image img = render::ReadPng(file.string());
        // A frame of another size (output.frame_size set on the way) cannot join the movie.
        if (img.width == render::EvenSize(first.width) &&
            img.height == render::EvenSize(first.height))
            writer.Add(img);
    }
    writer.Close();
}

}  // namespace nigori::serve

#include "serve/watch_source.h"

#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "case/case_loader.h"
#include "render/colormap.h"
#include "render/field_values.h"
#include "run/render_source.h"
#include "run/run_directory.h"
#include "serve/recorder.h"

namespace nigori::serve {

namespace fs = std::filesystem;
using json = nlohmann::json;

WatchSource::WatchSource(std::string runDir) : dir(std::move(runDir)) {
    const fs::path resolved = fs::path(dir) / "case.resolved.toml";
    if (!fs::is_regular_file(resolved)) {
        throw std::runtime_error(fmt::format(
            "--watch: {} is not the run directory of nigori run (it has no case.resolved.toml)",
            dir));
    }
    const Case c = LoadCaseFile(resolved.string());
    name = fs::path(dir).lexically_normal().filename().string();
    if (name.empty()) name = fs::path(dir).lexically_normal().parent_path().filename().string();
    spacing = static_cast<double>(c.sim.particles.spacing);
    smoothingRatio = static_cast<double>(c.sim.particles.smoothingRatio);
    rhoS = static_cast<double>(c.sim.sediment.rhoS);
    gravity = c.sim.fluid.gravity;
    frontReferenceX = static_cast<double>(c.sim.diagnostics.frontReferenceX);
    end = static_cast<double>(c.sim.time.end);
    Poll();
    worker = std::thread([this] { Work(); });
}

WatchSource::~WatchSource() {
    {
        std::lock_guard lock(m);
        stop = true;
    }
    wake.notify_all();
    changed.notify_all();
    worker.join();
}

std::string WatchSource::Movie(const std::string& branch, double fps) {
    if (!branch.empty() && branch != name)
        throw Refused(404, fmt::format("no branch '{}'", branch));
    // A temporary file of this request: nothing is written to the run directory.
    const fs::path file =
        fs::temp_directory_path() / fmt::format("nigori-serve-watch-{}-{}.mp4", getpid(), ++movies);
    std::string bytes;
    try {
        EncodeFrames((fs::path(dir) / "frames").string(), file.string(), fps);
        std::ifstream in(file, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    } catch (...) {
        std::error_code ec;
        fs::remove(file, ec);
        throw;
    }
    std::error_code ec;
    fs::remove(file, ec);
    return bytes;
}

void WatchSource::Shutdown() {
    {
        std::lock_guard lock(m);
        stop = true;
    }
    wake.notify_all();
    changed.notify_all();
}

void WatchSource::Work() {
    std::unique_lock lock(m);
    while (!stop) {
        wake.wait_for(lock, std::chrono::milliseconds(500), [&] { return stop; });
        if (stop) break;
        lock.unlock();
        bool any = false;
        try {
            any = Poll();
        } catch (const std::exception&) {
            // A file caught half-written: the next look finds it whole.
        }
        lock.lock();
        if (any) changed.notify_all();
    }
}

bool WatchSource::Poll() {
    bool any = false;
    // New complete lines of diagnostics.csv.
    std::vector<std::string> fresh;
    std::string head;
    {
        std::ifstream in(fs::path(dir) / "diagnostics.csv", std::ios::binary);
        std::size_t offset = 0;
        {
            std::lock_guard lock(m);
            offset = readOffset;
            head = header;
        }
        struct stat st {};
        const bool there = stat((fs::path(dir) / "diagnostics.csv").c_str(), &st) == 0;
        if (in && there) {
            in.seekg(0, std::ios::end);
            const std::size_t size = static_cast<std::size_t>(in.tellg());
            bool replaced = false;
            {
                std::lock_guard lock(m);
                replaced = inode != 0 && inode != st.st_ino;
                inode = st.st_ino;
            }
            if (size < offset || replaced) {  // rewritten (a resume keeps the rows up to its
                                              // checkpoint, in a new file renamed over it)
                offset = 0;
                head.clear();
                std::lock_guard lock(m);
                lines.clear();
            }
            in.seekg(static_cast<std::streamoff>(offset));
            std::string text(size - offset, '\0');
            in.read(text.data(), static_cast<std::streamsize>(text.size()));
            std::size_t start = 0, nl = 0;
            while ((nl = text.find('\n', start)) != std::string::npos) {
                std::string line = text.substr(start, nl - start);
                if (head.empty()) {
                    head = line;
                } else {
                    fresh.push_back(line);
                }
                start = nl + 1;
            }
            offset += start;
            std::lock_guard lock(m);
            if (offset != readOffset) any = true;
            readOffset = offset;
            header = head;
            for (auto& l : fresh) lines.push_back(std::move(l));
        }
    }
    // The newest field file.
    std::string newest;
    std::int64_t step = 0;
    double time = 0;
    try {
        const RenderSource src = OpenRenderSource(dir);
        if (!src.snapshots.empty()) {
            newest = src.snapshots.back().path;
            step = src.snapshots.back().step;
            time = src.snapshots.back().time;
            if (newest != snapshotPath) {
                auto mo = std::make_shared<Moment>();
                mo->particles = LoadSnapshot(src.snapshots.back());
                mo->branch = name;
                mo->time = time;
                mo->step = step;
                mo->spacing = src.spacing > 0 ? src.spacing : spacing;
                mo->smoothingRatio = smoothingRatio;
                mo->rhoS = rhoS;
                mo->gravity = gravity;
                std::lock_guard lock(m);
                moment = mo;
                snapshotPath = newest;
                any = true;
            }
        }
    } catch (const std::runtime_error&) {
        // No field file yet.
    }
    std::lock_guard lock(m);
    if (any || state.empty()) {
        json checkpoints = json::array();
        for (const CheckpointFile& f : ListCheckpoints((fs::path(dir) / "checkpoints").string()))
            checkpoints.push_back({{"name", fs::path(f.path).filename().string()},
                                   {"branch", name},
                                   {"file", f.path},
                                   {"step", f.step}});
        double t = moment ? moment->time : 0;
        std::int64_t s = moment ? moment->step : 0;
        if (!lines.empty()) {
            const std::string& last = lines.back();
            const std::size_t c1 = last.find(','), c2 = last.find(',', c1 + 1);
            try {
                t = std::stod(last.substr(0, c1));
                s = std::stoll(last.substr(c1 + 1, c2 - c1 - 1));
            } catch (const std::exception&) {
            }
        }
        ++version;
        json branch = {{"name", name},
                       {"origin", "run directory " + dir},
                       {"fromBranch", ""},
                       {"fromCheckpoint", ""},
                       {"changes", json::array()},
                       {"current", true},
                       {"time", t},
                       {"step", s},
                       {"end", end},
                       {"frontReferenceX", frontReferenceX},
                       {"rows", lines.size()},
                       {"rowsEpoch", 0},
                       {"hash", nullptr}};
        state = Dump(json({{"mode", "watch"},
                           {"readOnly", true},
                           {"version", version},
                           {"current", name},
                           {"running", nullptr},
                           {"queued", 0},
                           {"branches", json::array({branch})},
                           {"checkpoints", checkpoints},
                           {"console", json::array()},
                           {"fields", render::DrawableFields()},
                           {"colormaps", render::Colormap::Names()}}));
    }
    return any;
}

std::string WatchSource::State(std::uint64_t& v) {
    std::lock_guard lock(m);
    v = version;
    return state;
}

std::uint64_t WatchSource::WaitForChange(std::uint64_t seen, std::chrono::milliseconds timeout) {
    std::unique_lock lock(m);
    changed.wait_for(lock, timeout, [&] { return version > seen || stop; });
    return version;
}

std::string WatchSource::Rows(const std::string& branch, std::size_t from) {
    std::lock_guard lock(m);
    if (!branch.empty() && branch != name)
        throw Refused(404, fmt::format("no branch '{}'", branch));
    std::string text = header + "\n";
    for (std::size_t k = from; k < lines.size(); ++k) text += lines[k] + "\n";
    return text;
}

std::shared_ptr<const Moment> WatchSource::Latest(std::chrono::milliseconds) {
    std::lock_guard lock(m);
    return moment;
}

std::uint64_t WatchSource::Submit(const std::string&) {
    throw Refused(403, "watching a run directory is read-only");
}

CommandOutcome WatchSource::Wait(std::uint64_t id, std::chrono::milliseconds) {
    throw Refused(404, fmt::format("no command {}: watching a run directory is read-only", id));
}

void WatchSource::Pause() { throw Refused(403, "watching a run directory is read-only"); }

}  // namespace nigori::serve

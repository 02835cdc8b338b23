#include "run/render_source.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "case/case_loader.h"
#include "io/field_reader.h"
#include "replay/checkpoint.h"
#include "run/start.h"

namespace nigori {

namespace fs = std::filesystem;

namespace {

bool IsCheckpointFile(const fs::path& p) {
    return p.extension() == ".ckpt" || p.extension() == ".nigori";
}

bool HasCheckpoints(const fs::path& dir) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.is_regular_file() && IsCheckpointFile(e.path())) return true;
    return false;
}

// Checkpoints (replay module): ListCheckpoints gives the snapshots of a checkpoint file or
// directory (kind Checkpoint, time and step from each header, damaged files skipped with a
// warning) and the spacing from the case a checkpoint carries; LoadCheckpoint rebuilds the
// simulation of that case and restores the state, so every State field is there (derived
// fields are rebuilt where Restore rebuilds them, otherwise zero).

void ListCheckpoints(const fs::path& path, RenderSource& s) {
    std::vector<fs::path> files;
    if (fs::is_directory(path)) {
        for (const auto& e : fs::directory_iterator(path))
            if (e.is_regular_file() && IsCheckpointFile(e.path())) files.push_back(e.path());
        std::sort(files.begin(), files.end());
    } else {
        files.push_back(path);
    }
    bool haveCase = false;
    for (const fs::path& f : files) {
        const CheckpointSummary h = ReadCheckpointHeader(f.string());
        if (!h.problem.empty()) {
            if (files.size() == 1) throw std::runtime_error(f.string() + ": " + h.problem);
            spdlog::warn("{}: {}; skipped", f.string(), h.problem);
            continue;
        }
        s.snapshots.push_back({SnapshotKind::Checkpoint, f.string(), h.time, h.step});
        if (!haveCase) {
            try {
                const Checkpoint ck = ReadCheckpointFile(f.string());
                const Case c = LoadCaseString(ck.caseText, f.string());
                s.spacing = static_cast<double>(c.sim.particles.spacing);
                s.smoothingRatio = static_cast<double>(c.sim.particles.smoothingRatio);
                haveCase = true;
            } catch (const std::exception& e) {
                // A checkpoint whose header reads but whose body does not (a checksum
                // mismatch) cannot be drawn either: an error for it alone, else skipped.
                const std::string what = e.what();
                const std::string msg =
                    what.rfind(f.string(), 0) == 0 ? what : f.string() + ": " + what;
                if (files.size() == 1) throw std::runtime_error(msg);
                spdlog::warn("{}; skipped", msg);
                s.snapshots.pop_back();
            }
        }
    }
}

ParticleArrays LoadCheckpoint(const std::string& path) {
    return StartFromCheckpoint(ReadCheckpointFile(path), path).sim->Particles();
}

/// Spacing and h / d0 from the case.resolved.toml of a run directory, if there is one.
void ReadCase(const fs::path& runDir, RenderSource& s) {
    const fs::path resolved = runDir / "case.resolved.toml";
    if (!fs::is_regular_file(resolved)) return;
    try {
        const Case c = LoadCaseFile(resolved.string());
        s.spacing = static_cast<double>(c.sim.particles.spacing);
        s.smoothingRatio = static_cast<double>(c.sim.particles.smoothingRatio);
        const DomainSettings& d = c.sim.domain;
        if (!d.automatic && (d.periodicX || d.periodicY)) {
            s.images = {d.periodicX, d.periodicY, d.lower, d.upper,
                        (2 * s.smoothingRatio + 1) * s.spacing};
        }
    } catch (const std::exception& e) {
        spdlog::warn("cannot read {} ({}); the particle spacing is estimated from the particles",
                     resolved.string(), e.what());
    }
}

void AddFieldFiles(const fs::path& dir, RenderSource& s) {
    for (const FieldFileInfo& f : ListFieldFiles(dir.string()))
        s.snapshots.push_back({SnapshotKind::FieldFile, f.path, f.time, f.step});
}

}  // namespace

RenderSource OpenRenderSource(const std::string& src) {
    const fs::path path(src);
    std::error_code ec;
    if (!fs::exists(path, ec)) throw std::runtime_error(src + ": no such file or directory");
    RenderSource s;
    if (fs::is_directory(path)) {
        const bool isRun = fs::is_directory(path / "fields");
        const fs::path fields = isRun ? path / "fields" : path;
        s.description = fmt::format("{} {}", isRun ? "run directory" : "directory", src);
        if (isRun) ReadCase(path, s);
        if (!isRun && fs::is_regular_file(path.parent_path() / "case.resolved.toml"))
            ReadCase(path.parent_path(), s);
        AddFieldFiles(fields, s);
        if (s.snapshots.empty()) {
            if (path.filename() == "checkpoints" || HasCheckpoints(path)) {
                s.description = "checkpoints in " + src;
                ListCheckpoints(path, s);
            } else if (HasCheckpoints(path / "checkpoints")) {
                s.description = "checkpoints of run directory " + src;
                ListCheckpoints(path / "checkpoints", s);
            }
        }
        if (s.snapshots.empty()) {
            throw std::runtime_error(fmt::format(
                "{}: no field files (fields_<step>.h5){}", src,
                isRun ? " in fields/" : "; SRC is a run directory, a field file or a checkpoint"));
        }
    } else if (IsCheckpointFile(path)) {
        s.description = "checkpoint " + src;
        ListCheckpoints(path, s);
    } else if (path.extension() == ".xmf") {
        s.description = "field series " + src;
        if (fs::is_regular_file(path.parent_path().parent_path() / "case.resolved.toml"))
            ReadCase(path.parent_path().parent_path(), s);
        AddFieldFiles(path.parent_path().empty() ? fs::path(".") : path.parent_path(), s);
        if (s.snapshots.empty()) throw std::runtime_error(src + ": no field files beside it");
    } else if (path.extension() == ".h5") {
        s.description = "field file " + src;
        const FieldFileInfo f = ReadFieldFileInfo(src);
        s.snapshots.push_back({SnapshotKind::FieldFile, src, f.time, f.step});
        const fs::path runDir = fs::absolute(path).parent_path().parent_path();
        ReadCase(runDir, s);
    } else {
        throw std::runtime_error(
            fmt::format("{}: not a run directory, field file (.h5) or checkpoint (.ckpt)", src));
    }
    std::stable_sort(s.snapshots.begin(), s.snapshots.end(),
                     [](const SnapshotRef& a, const SnapshotRef& b) { return a.time < b.time; });
    for (SnapshotRef& r : s.snapshots) r.images = s.images;
    return s;
}

void AddPeriodicImages(const PeriodicImages& images, ParticleArrays& p) {
    if (!images.Any()) return;
    const Vec2 period = images.upper - images.lower;
    const auto fields = p.Fields();
    const std::size_t n = p.Size();
    // -1, 0 or +1 periods along an axis: towards the far side for a particle near one side.
    const auto side = [&](int a, const Vec2& x) {
        if (!(a == 0 ? images.x : images.y)) return 0;
        if (x[a] - images.lower[a] < images.margin) return 1;
        if (images.upper[a] - x[a] < images.margin) return -1;
        return 0;
    };
    for (std::size_t i = 0; i < n; ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        const int sx = side(0, p.x[i]), sy = side(1, p.x[i]);
        const auto copy = [&](int kx, int ky) {
            for (const FieldInfo& f : fields) {
                std::visit(
                    [&](auto* v) {
                        const auto value = (*v)[i];
                        v->push_back(value);
                    },
                    f.data);
            }
            p.x.back() += Vec2(kx * period.x(), ky * period.y());
        };
        if (sx != 0) copy(sx, 0);
        if (sy != 0) copy(0, sy);
        if (sx != 0 && sy != 0) copy(sx, sy);
    }
}

ParticleArrays LoadSnapshot(const SnapshotRef& s, const std::vector<std::string>& only) {
    ParticleArrays p;
    switch (s.kind) {
        case SnapshotKind::FieldFile:
            p = ReadFieldFile(s.path, only);
            break;
        case SnapshotKind::Checkpoint:
            p = LoadCheckpoint(s.path);
            break;
    }
    AddPeriodicImages(s.images, p);
    return p;
}

}  // namespace nigori

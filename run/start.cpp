#include "run/start.h"

#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

#include "core/geometry.h"

namespace nigori {

namespace {

std::string RefusedMessage(const std::vector<KeyChange>& keys) {
    return fmt::format(
        "{}: describe(s) the particle set (geometry, spacing, particle count), which a "
        "checkpoint's state cannot change",
        ListKeys(keys));
}

/// B, what a particle costs at most in a run (state, lists, PPE, multigrid; issue 19 holds the
/// measured peak RSS per particle under this).
constexpr double BytesPerParticle = 2048;

std::string Gigabytes(double bytes) { return fmt::format("{:.3g} GB", bytes / 1e9); }

/// Bytes of address space this process holds now (libraries, heap, thread stacks).
double AddressSpaceInUse() {
    std::ifstream statm("/proc/self/statm");
    double pages = 0;
    statm >> pages;
    return statm ? pages * static_cast<double>(::sysconf(_SC_PAGE_SIZE)) : 0.0;
}

/// B, what this process may still allocate: the machine's memory, or less under an address-
/// space or data limit (ulimit -v, ulimit -d); < 0 when unknown.
double UsableMemory() {
    double memory = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) *
                    static_cast<double>(::sysconf(_SC_PAGE_SIZE));
    if (memory <= 0) memory = -1;
    for (const int resource : {RLIMIT_AS, RLIMIT_DATA}) {
        rlimit limit{};
        if (::getrlimit(resource, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) continue;
        double bytes = static_cast<double>(limit.rlim_cur);
        if (resource == RLIMIT_AS) bytes = std::max(0.0, bytes - AddressSpaceInUse());
        if (memory < 0 || bytes < memory) memory = bytes;
    }
    return memory;
}

/// B per cell of the neighbour grid, which is dense over the domain (cell starts and fill
/// counts, int32 each, and room for a second grid).
constexpr double BytesPerCell = 16;

/// The neighbour grid's cells (of the kernel support) over the domain, estimated before the
/// particles are made, and the key that sets the domain.
struct GridEstimate {
    double cells = 0;
    double width = 0, height = 0;  ///< m, of the domain
    std::string key;
};

GridEstimate EstimateGrid(const SimulationSettings& s) {
    GridEstimate g;
    const double d0 = s.particles.spacing;
    const double re = 2 * static_cast<double>(s.particles.smoothingRatio) * d0;
    double lox = 0, loy = 0, hix = 0, hiy = 0;
    if (!s.domain.automatic) {
        lox = s.domain.lower.x(), loy = s.domain.lower.y();
        hix = s.domain.upper.x(), hiy = s.domain.upper.y();
        g.key = "domain.upper";
    } else {
        // As ResolveDomain: the bounding box of the geometry (walls with their dummy layers),
        // grown by 10 % of its size + 4 h on every side and by its height again above.
        lox = loy = std::numeric_limits<double>::max();
        hix = hiy = std::numeric_limits<double>::lowest();
        double largest = -1;
        const auto take = [&](double x0, double y0, double x1, double y1, std::string key) {
            lox = std::min(lox, x0), loy = std::min(loy, y0);
            hix = std::max(hix, x1), hiy = std::max(hiy, y1);
            if (const double size = std::max(x1 - x0, y1 - y0); size > largest) {
                largest = size;
                g.key = std::move(key);
            }
        };
        for (std::size_t i = 0; i < s.fluidBlocks.size(); ++i) {
            const FluidBlock& b = s.fluidBlocks[i];
            take(b.lower.x(), b.lower.y(), b.upper.x(), b.upper.y(),
                 fmt::format("fluid[{}].box", i));
        }
        const double layers = (DummyLayers(re, d0) + 1) * d0;
        for (std::size_t i = 0; i < s.walls.size(); ++i) {
            double x0 = std::numeric_limits<double>::max(), y0 = x0;
            double x1 = std::numeric_limits<double>::lowest(), y1 = x1;
            for (const Vec2& p : s.walls[i].points) {
                x0 = std::min(x0, p.x() - layers), y0 = std::min(y0, p.y() - layers);
                x1 = std::max(x1, p.x() + layers), y1 = std::max(y1, p.y() + layers);
            }
            take(x0, y0, x1, y1, fmt::format("wall[{}].points", i));
        }
        if (largest < 0) return g;
        const double margin = 0.1 * std::max(hix - lox, hiy - loy) + 4 * re;
        const double height = hiy - loy;
        lox -= margin, loy -= margin;
        hix += margin, hiy += margin + height;
    }
    g.width = std::max(0.0, hix - lox);
    g.height = std::max(0.0, hiy - loy);
    g.cells = std::max(1.0, std::ceil(g.width / re)) * std::max(1.0, std::ceil(g.height / re));
    return g;
}

}  // namespace

void CheckParticleBudget(const Case& c) {
    const ParticleEstimate e = EstimateParticles(c.sim);
    const double total = e.Total();
    const double memory = UsableMemory();
    const GridEstimate grid = EstimateGrid(c.sim);
    const double gridBytes = grid.cells * BytesPerCell;
    const double needed = total * BytesPerParticle + gridBytes;
    if (memory < 0 || needed <= 0.9 * memory) return;
    if (total * BytesPerParticle <= 0.9 * memory) {
        // A domain far larger than the water (a wall point far away, a giant domain.upper).
        throw std::runtime_error(fmt::format(
            "{}: the domain ({:.3g} m x {:.3g} m) would need a neighbour grid of {:.3g} cells "
            "of the kernel support, about {} of memory, more than the {} this process may use "
            "(the machine's memory, or ulimit -v): raise particles.spacing (now {:g} m) or "
            "shrink {}{}",
            grid.key, grid.width, grid.height, grid.cells, Gigabytes(needed), Gigabytes(memory),
            static_cast<double>(c.sim.particles.spacing), grid.key,
            c.sim.domain.automatic ? ", or give domain.lower and domain.upper around the water"
                                   : " and domain.lower"));
    }
    // The key that drives it: the largest block or wall.
    std::string driver = "particles.spacing";
    std::string name;
    double largest = 0;
    for (std::size_t i = 0; i < e.fluid.size(); ++i) {
        if (e.fluid[i] <= largest) continue;
        largest = e.fluid[i];
        driver = fmt::format("fluid[{}].box", i);
        name = c.sim.fluidBlocks[i].name;
    }
    for (std::size_t i = 0; i < e.walls.size(); ++i) {
        if (e.walls[i] <= largest) continue;
        largest = e.walls[i];
        driver = fmt::format("wall[{}].points", i);
        name = c.sim.walls[i].name;
    }
    // "KEY: message", so that a message that adds the case file names file and key.
    throw std::runtime_error(fmt::format(
        "{}: the case would make about {:.3g} particles ({:.3g} from {} '{}'), about {} of "
        "memory, more than the {} this process may use (the machine's memory, or ulimit -v): "
        "raise particles.spacing (now {:g} m) or shrink {}",
        driver, total, largest, driver, name, Gigabytes(needed), Gigabytes(memory),
        static_cast<double>(c.sim.particles.spacing), driver));
}

StateKeysRefused::StateKeysRefused(std::vector<KeyChange> keys_)
    : std::runtime_error(RefusedMessage(keys_)), keys(std::move(keys_)) {}

std::string ListKeys(const std::vector<KeyChange>& changes) {
    std::vector<std::string> keys;
    for (const KeyChange& k : changes) keys.push_back(k.path);
    if (keys.size() > 6) {
        const std::size_t more = keys.size() - 5;
        keys.resize(5);
        keys.push_back(fmt::format("{} more", more));
    }
    return fmt::format("{}", fmt::join(keys, ", "));
}

std::vector<KeyChange> StateChanges(const std::vector<KeyChange>& changes) {
    std::vector<KeyChange> state;
    for (const KeyChange& k : changes)
        if (k.describesState) state.push_back(k);
    return state;
}

ChangedCase ApplyOverrides(const Case& base, const std::vector<std::string>& overrides,
                           const std::string& sourceName) {
    ChangedCase out;
    out.c = LoadCaseString(ResolvedToml(base), sourceName, overrides);
    out.c.sourcePath = base.sourcePath;
    out.changes = DiffCases(base, out.c);
    if (auto state = StateChanges(out.changes); !state.empty())
        throw StateKeysRefused(std::move(state));
    return out;
}

RunStart StartFromCase(const Case& c) {
    RunStart s;
    s.c = c;
    CheckParticleBudget(c);
    s.sim = std::make_unique<Simulation>(c.sim);
    return s;
}

RunStart StartFromCheckpoint(const Checkpoint& ck, const std::string& where,
                             const std::vector<std::string>& overrides) {
    RunStart s;
    const Case base = LoadCaseString(ck.caseText, where);
    if (overrides.empty()) {
        s.c = base;
    } else {
        ChangedCase changed = ApplyOverrides(base, overrides, where);
        s.c = std::move(changed.c);
        s.changes = std::move(changed.changes);
    }
    s.sim = RestoreSimulation(s.c, ck, where);
    s.asParent = ParentRecord(ck, where, s.changes);
    s.inherited = ck.parent;
    return s;
}

std::unique_ptr<Simulation> RestoreSimulation(const Case& c, const Checkpoint& ck,
                                              const std::string& where) {
    try {
        CheckParticleBudget(c);
    } catch (const std::runtime_error& e) {  // name the checkpoint, whose case it is
        throw std::runtime_error(fmt::format("{}: {}", where, e.what()));
    }
    auto sim = std::make_unique<Simulation>(c.sim);
    RestoreCheckpoint(ck, *sim, where);
    return sim;
}

CheckpointParent ParentRecord(const Checkpoint& ck, const std::string& where,
                              const std::vector<KeyChange>& changes) {
    CheckpointParent parent;
    parent.checkpoint = where;
    parent.stateHash = ck.stateHash;
    parent.fileHash = ck.checksum;
    parent.time = static_cast<double>(ck.counters.time);
    parent.step = ck.counters.step;
    for (const KeyChange& k : changes) parent.changes.push_back({k.path, k.before, k.after});
    return parent;
}

}  // namespace nigori

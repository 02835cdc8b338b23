#include "run/start.h"

#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <utility>

#include "core/geometry.h"
#include "core/neighbour_grid.h"
#include "core/neighbours.h"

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

/// B per particle that a neighbour list wider than the default one (scheme.list_skin) adds
/// to BytesPerParticle: pi (R / d0)^2 entries of int32, twice (the lists and the threads'
/// buffers), beyond those of the list radius R with no skin of its own.
double ExtraListBytes(const SimulationSettings& s) {
    const double d0 = s.particles.spacing;
    const double support = 2 * s.particles.smoothingRatio * d0;
    const double skin = NeighbourSkin(s, d0, s.time.maxDt);
    const double unskinned = skin - static_cast<double>(s.scheme.listSkin) * d0;
    const auto entries = [&](double radius) {
        const double r = radius / d0;
        return Pi * r * r;
    };
    return std::max(0.0, 8 * (entries(support + skin) - entries(support + unskinned)));
}

std::string Gigabytes(double bytes) { return fmt::format("{:.3g} GB", bytes / 1e9); }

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

namespace {

/// The first number of a one-line file ("max" and unreadable files: negative).
double ReadNumber(const char* path) {
    std::ifstream in(path);
    double v = -1;
    if (!(in >> v)) return -1;
    return v;
}

/// B the process maps (virtual size) and its data segment, from /proc/self/statm.
std::pair<double, double> MappedBytes() {
    std::ifstream in("/proc/self/statm");
    double size = 0, resident = 0, shared = 0, text = 0, lib = 0, data = 0;
    in >> size >> resident >> shared >> text >> lib >> data;
    const double page = static_cast<double>(::sysconf(_SC_PAGE_SIZE));
    return {size * page, data * page};
}

}  // namespace

MemoryBudget AvailableMemory(double maxMemory) {
    MemoryBudget b;
    b.bytes = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) *
              static_cast<double>(::sysconf(_SC_PAGE_SIZE));
    b.limit = "this machine's memory";
    const auto consider = [&](double bytes, const char* what) {
        if (bytes >= 0 && (b.bytes <= 0 || bytes < b.bytes)) {
            b.bytes = std::max(bytes, 0.0);
            b.limit = what;
        }
    };
    const auto [mapped, data] = MappedBytes();
    rlimit lim{};
    if (getrlimit(RLIMIT_AS, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY)
        consider(static_cast<double>(lim.rlim_cur) - mapped, "the address-space limit (ulimit -v)");
    if (getrlimit(RLIMIT_DATA, &lim) == 0 && lim.rlim_cur != RLIM_INFINITY)
        consider(static_cast<double>(lim.rlim_cur) - data, "the data-size limit (ulimit -d)");
    if (const double max = ReadNumber("/sys/fs/cgroup/memory.max"); max > 0)
        consider(max - std::max(ReadNumber("/sys/fs/cgroup/memory.current"), 0.0),
                 "the cgroup's memory.max");
    if (maxMemory > 0) consider(maxMemory, "--max-memory");
    return b;
}

double ParseMemorySize(const std::string& text) {
    std::size_t used = 0;
    double v = -1;
    try {
        v = std::stod(text, &used);
    } catch (const std::exception&) {
        return -1;
    }
    if (!std::isfinite(v) || v <= 0) return -1;
    std::string unit = text.substr(used);
    for (char& ch : unit) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    if (unit.size() > 1 && unit.back() == 'B') unit.pop_back();
    if (unit.size() > 1 && unit.back() == 'I') unit.pop_back();
    static const std::string units = "KMGT";
    if (unit.empty() || unit == "B") return v;
    const std::size_t k = units.find(unit);
    if (unit.size() != 1 || k == std::string::npos) return -1;
    return v * std::pow(1024.0, static_cast<double>(k + 1));
}

void CheckParticleBudget(const Case& c, double maxMemory) {
    const ParticleEstimate e = EstimateParticles(c.sim);
    const double total = e.Total();
    const MemoryBudget budget = AvailableMemory(maxMemory);
    if (budget.bytes <= 0 && budget.limit == "this machine's memory") return;  // unknown
    const double memory = budget.bytes;
    const GridEstimate grid = EstimateGrid(c.sim);
    // The grid is clipped to the particles when the domain holds far more cells than
    // particles (NeighbourGrid::MaxCells).
    const double gridBytes =
        std::min(grid.cells, NeighbourGrid::MaxCells(static_cast<std::size_t>(total))) *
        BytesPerCell;
    const double needed = total * (BytesPerParticle + ExtraListBytes(c.sim)) + gridBytes;
    if (needed <= 0.9 * memory) return;
    if (gridBytes > total * BytesPerParticle) {
        // A domain far larger than the water (a wall point far away, a giant domain.upper).
        throw std::runtime_error(fmt::format(
            "{}: the domain ({:.3g} m x {:.3g} m) would need a neighbour grid of {:.3g} cells "
            "of the kernel support, about {} of memory, more than the {} free under {}: raise "
            "particles.spacing (now {:g} m) or shrink {}{}",
            grid.key, grid.width, grid.height, grid.cells, Gigabytes(needed), Gigabytes(memory),
            budget.limit, static_cast<double>(c.sim.particles.spacing), grid.key,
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
        "memory, more than the {} free under {}: raise particles.spacing (now {:g} m) or "
        "shrink {}",
        driver, total, largest, driver, name, Gigabytes(needed), Gigabytes(memory), budget.limit,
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

RunStart StartFromCase(const Case& c, double maxMemory) {
    RunStart s;
    s.c = c;
    CheckParticleBudget(c, maxMemory);
    s.sim = std::make_unique<Simulation>(c.sim);
    return s;
}

RunStart StartFromCheckpoint(const Checkpoint& ck, const std::string& where,
                             const std::vector<std::string>& overrides, double maxMemory) {
    RunStart s;
    const Case base = LoadCaseString(ck.caseText, where);
    if (overrides.empty()) {
        s.c = base;
    } else {
        ChangedCase changed = ApplyOverrides(base, overrides, where);
        s.c = std::move(changed.c);
        s.changes = std::move(changed.changes);
    }
    s.sim = RestoreSimulation(s.c, ck, where, maxMemory);
    s.asParent = ParentRecord(ck, where, s.changes);
    s.inherited = ck.parent;
    return s;
}

std::unique_ptr<Simulation> RestoreSimulation(const Case& c, const Checkpoint& ck,
                                              const std::string& where, double maxMemory) {
    try {
        CheckParticleBudget(c, maxMemory);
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

#include "run/start.h"

#include <fmt/format.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <utility>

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
    const MemoryBudget memory = AvailableMemory(maxMemory);
    const double needed = total * BytesPerParticle;
    if (memory.bytes <= 0 && memory.limit == "this machine's memory") return;  // unknown
    if (needed <= 0.9 * memory.bytes) return;
    // The key that drives it: the largest block or wall.
    std::string driver = "";
    double largest = 0;
    for (std::size_t i = 0; i < e.fluid.size(); ++i) {
        if (e.fluid[i] <= largest) continue;
        largest = e.fluid[i];
        driver = fmt::format("fluid[{}].box ('{}')", i, c.sim.fluidBlocks[i].name);
    }
    for (std::size_t i = 0; i < e.walls.size(); ++i) {
        if (e.walls[i] <= largest) continue;
        largest = e.walls[i];
        driver = fmt::format("wall[{}].points ('{}')", i, c.sim.walls[i].name);
    }
    throw std::runtime_error(fmt::format(
        "the case would make about {:.3g} particles ({:.3g} from {}), about {} of memory, "
        "more than the {} free under {}: raise particles.spacing (now {:g} m) or shrink {}",
        total, largest, driver, Gigabytes(needed), Gigabytes(memory.bytes), memory.limit,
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
    CheckParticleBudget(c, maxMemory);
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

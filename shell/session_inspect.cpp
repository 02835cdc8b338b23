// The commands that look at a branch without changing it: status, get, probe, stats, render
// and diff.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <unordered_map>

#include "case/case_loader.h"
#include "render/field_values.h"
#include "render/frame_renderer.h"
#include "render/png_io.h"
#include "run/render_cli.h"
#include "shell/session.h"
#include "shell/session_detail.h"

namespace nigori::shell {

namespace fs = std::filesystem;
using namespace detail;

namespace {

/// One number per particle of a registry field (vectors: magnitude; also the vectors).
struct FieldData {
    std::string name, unit;
    bool onWalls = false;
    bool vector = false;
    std::vector<double> values;
    std::vector<Vec2> vectors;
};

FieldData GetField(Simulation& sim, const std::string& name) {
    ParticleArrays& p = sim.Particles();
    FieldData f;
    for (const FieldInfo& info : p.Fields()) {
        if (info.name != name) continue;
        f.name = name;
        f.unit = info.unit == "1" ? "" : info.unit;
        std::visit(
            [&](auto* data) {
                using T = typename std::remove_pointer_t<decltype(data)>::value_type;
                for (const T& v : *data) {
                    if constexpr (std::is_same_v<T, Vec2>) {
                        f.vector = true;
                        f.vectors.push_back(v);
                        f.values.push_back(static_cast<double>(v.norm()));
                    } else {
                        f.values.push_back(static_cast<double>(v));
                    }
                }
            },
            info.data);
        f.onWalls = name != "position" && render::ExtractField(p, name).onWalls;
        return f;
    }
    std::vector<std::string> names;
    for (const FieldInfo& info : p.Fields()) names.push_back(info.name);
    throw CommandError(
        fmt::format("no field '{}'; the fields are: {}", name, fmt::join(names, ", ")));
}

bool Carries(const ParticleArrays& p, std::size_t i, bool onWalls) {
    return p.Type(i) == (onWalls ? ParticleType::Wall : ParticleType::Fluid);
}

std::string WithUnit(double v, const std::string& unit) {
    return unit.empty() ? fmt::format("{:.6g}", v) : fmt::format("{:.6g} {}", v, unit);
}

/// The front: the case's front probes, else the furthest fluid particle.
std::vector<std::pair<std::string, double>> Fronts(Simulation& sim) {
    std::vector<std::pair<std::string, double>> out;
    const Diagnostics d = sim.Diagnose();
    const auto& probes = sim.Settings().probes;
    for (std::size_t k = 0; k < probes.size() && k < d.probes.size(); ++k) {
        if (probes[k].kind == ProbeKind::Front || probes[k].kind == ProbeKind::CurrentFront) {
            out.emplace_back(d.probes[k].first, static_cast<double>(d.probes[k].second));
        }
    }
    if (out.empty()) {
        double x = -std::numeric_limits<double>::infinity();
        const ParticleArrays& p = sim.Particles();
        for (std::size_t i = 0; i < p.Size(); ++i)
            if (p.Type(i) == ParticleType::Fluid) x = std::max(x, static_cast<double>(p.x[i].x()));
        out.emplace_back("furthest fluid x", x);
    }
    return out;
}

}  // namespace

void Session::Status(const Args& a) {
    NeedArgs(a, 0, 0, "status");
    Branch& b = Current();
    Simulation& sim = *b.sim;
    const ParticleArrays& p = sim.Particles();
    std::size_t count[4] = {0, 0, 0, 0};
    for (std::size_t i = 0; i < p.Size(); ++i) ++count[std::min<std::size_t>(p.type[i], 3)];
    Print("branch {}: case '{}', from {}\n", b.name, b.c.name, b.origin);
    Print("time {:.6g} s, step {}, dt {:.3e} s (next stable {:.3e} s), end {} s\n", sim.Time(),
          sim.StepCount(), static_cast<double>(sim.LastDt()),
          static_cast<double>(sim.StableTimeStep()), static_cast<double>(b.c.sim.time.end));
    Print("particles {}: fluid {}, wall {}, dummy {}, retired {}\n", p.Size(), count[0], count[1],
          count[2], count[3]);
    Print("pressure: {} iterations, residual {:.3e}{}\n", sim.LastPpeIterations(),
          static_cast<double>(sim.LastPpeResidual()),
          sim.Counters().lastConverged ? "" : " (not converged)");
    if (sim.HasSediment()) {
        Print(
            "sediment ({} settling): suspended {:.6g} m^3/m, deposited {:.6g} m^3/m, left the "
            "domain {:.6g} m^3/m\n",
            sim.SettlingModelName(), static_cast<double>(sim.SuspendedVolume()),
            static_cast<double>(sim.DepositedVolume()), static_cast<double>(sim.RetiredVolume()));
    } else {
        Print("sediment: none\n");
    }
    for (const auto& [name, x] : Fronts(sim)) Print("front: {} = {:.6g} m\n", name, x);
    const Diagnostics d = sim.Diagnose();
    const auto& probes = sim.Settings().probes;
    for (std::size_t k = 0; k < probes.size() && k < d.probes.size(); ++k)
        if (probes[k].kind == ProbeKind::Deposit)
            Print("deposit: {} = {:.6g} kg/m\n", d.probes[k].first,
                  static_cast<double>(d.probes[k].second));
    Print("state hash {}\n", HashText(sim.StateHash()));
}

void Session::Get(const Args& a) {
    NeedArgs(a, 0, 1, "get");
    const Branch& b = Current();
    const std::vector<CaseValue> values = CaseValues(b.c);
    const std::string key = a.empty() ? "" : NormalKey(a[0]);
    std::string out;
    for (const CaseValue& v : values) {
        const bool exact = v.path == key;
        const bool under = key.empty() || v.path.rfind(key + ".", 0) == 0;
        if (!exact && !under) continue;
        out += fmt::format("{} = {}{}", v.path, ValueText(v.value),
                           v.unit.empty() ? "" : "  # " + v.unit);
        if (exact)
            out += fmt::format("\n  {}{}", v.description,
                               v.describesState ? " (describes the state: fixed)" : "");
        out += "\n";
    }
    if (out.empty()) {
        std::string close;
        const std::string last = key.substr(key.rfind('.') + 1);
        for (const CaseValue& v : values) {
            if (v.path.find(last) != std::string::npos && close.size() < 200)
                close += (close.empty() ? "" : ", ") + v.path;
        }
        throw CommandError(fmt::format("get: no setting '{}'{}; get alone lists them all", a[0],
                                       close.empty() ? "" : " (close: " + close + ")"));
    }
    Print("{}", out);
}

void Session::Probe(const Args& a) {
    if (a.size() < 2) throw CommandError("usage: probe X Y [FIELD...] (X, Y in metres)");
    Branch& b = Current();
    Simulation& sim = *b.sim;
    const Vec2 at(static_cast<Real>(Number(a[0], "probe X")),
                  static_cast<Real>(Number(a[1], "probe Y")));
    Args fields(a.begin() + 2, a.end());
    if (fields.empty()) {
        fields = {"velocity", "pressure"};
        if (sim.HasSediment()) fields.push_back("concentration");
    }
    const ParticleArrays& p = sim.Particles();
    const double support = static_cast<double>(sim.Kernel().Support());
    Print("probe at ({}, {}) m, t = {:.6g} s:\n", a[0], a[1], sim.Time());
    for (const std::string& name : fields) {
        const FieldData f = GetField(sim, name);
        double wsum = 0, value = 0;
        Vec2 vec(0, 0);
        int n = 0;
        for (std::size_t i = 0; i < p.Size(); ++i) {
            if (!Carries(p, i, f.onWalls)) continue;
            const double r = static_cast<double>((p.x[i] - at).norm());
            if (r >= support) continue;
            const double w = static_cast<double>(sim.Kernel().W(static_cast<Real>(r)));
            wsum += w;
            value += w * f.values[i];
            if (f.vector) vec += static_cast<Real>(w) * f.vectors[i];
            ++n;
        }
        if (n == 0) {
            Print("  {:<14} no {} particle within {:.4g} m\n", name, f.onWalls ? "wall" : "fluid",
                  support);
        } else if (f.vector) {
            vec /= static_cast<Real>(wsum);
            Print("  {:<14} ({:.6g}, {:.6g}) {}, |{}| {:.6g} ({} particles)\n", name,
                  static_cast<double>(vec.x()), static_cast<double>(vec.y()), f.unit, name,
                  static_cast<double>(vec.norm()), n);
        } else {
            Print("  {:<14} {} ({} particles)\n", name, WithUnit(value / wsum, f.unit), n);
        }
    }
}

void Session::Stats(const Args& a) {
    NeedArgs(a, 1, 1, "stats");
    Branch& b = Current();
    Simulation& sim = *b.sim;
    const FieldData f = GetField(sim, a[0]);
    const ParticleArrays& p = sim.Particles();
    std::size_t n = 0, lo = 0, hi = 0;
    double sum = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (!Carries(p, i, f.onWalls)) continue;
        if (n == 0 || f.values[i] < f.values[lo]) lo = i;
        if (n == 0 || f.values[i] > f.values[hi]) hi = i;
        sum += f.values[i];
        ++n;
    }
    const char* who = f.onWalls ? "wall" : "fluid";
    if (n == 0) {
        Print("{}: no {} particles\n", f.name, who);
        return;
    }
    const auto where = [&](std::size_t i) {
        return fmt::format("particle {} at ({:.4g}, {:.4g}) m", p.id[i],
                           static_cast<double>(p.x[i].x()), static_cast<double>(p.x[i].y()));
    };
    Print("{}{} over {} {} particles, t = {:.6g} s:\n", f.vector ? "|" + f.name + "|" : f.name,
          f.unit.empty() ? "" : " [" + f.unit + "]", n, who, sim.Time());
    Print("  min  {:.6g}  ({})\n  max  {:.6g}  ({})\n  mean {:.6g}\n", f.values[lo], where(lo),
          f.values[hi], where(hi), sum / static_cast<double>(n));
}

void Session::Render(const Args& a) {
    Branch& b = Current();
    cli::RenderArgs args;
    CLI::App app("render FILE.png [OPTIONS]", "render");
    app.add_option("FILE", args.out, "PNG file to write")->required();
    cli::AddFrameOptions(&app, args);
    std::vector<std::string> reversed(a.rbegin(), a.rend());
    try {
        app.parse(reversed);
    } catch (const CLI::ParseError& e) {
        throw CommandError(
            fmt::format("render: {} (usage: render FILE.png [--field F] [--view "
                        "X0,X1,Y0,Y1] ..., see help render)",
                        e.what()));
    }
    render::FrameOptions frame;
    try {
        frame = cli::FrameOptionsOf(args);
        render::CheckDrawableField(frame.field);
    } catch (const std::invalid_argument& e) {
        throw CommandError(fmt::format("render: {}", e.what()));
    }
    if (!(frame.spacing > 0)) frame.spacing = static_cast<double>(b.c.sim.particles.spacing);
    frame.smoothingRatio = static_cast<double>(b.c.sim.particles.smoothingRatio);
    frame.timeDecimals = 3;
    const auto t0 = Clock::now();
    if (!renderer) renderer = std::make_unique<render::FrameRenderer>();
    const render::Image img = renderer->Render(b.sim->Particles(), b.sim->Time(), frame);
    const fs::path path(args.out);
    if (path.has_parent_path()) fs::create_directories(path.parent_path());
    render::WritePng(img, path.string());
    Print("wrote {} ({}x{}, {} at t = {:.6g} s, {:.2f} s)\n", path.string(), img.width, img.height,
          frame.field, b.sim->Time(), Since(t0));
}

void Session::Diff(const Args& a) {
    NeedArgs(a, 2, 2, "diff");
    Branch& A = Find(a[0]);
    Branch& B = Find(a[1]);
    Simulation& sa = *A.sim;
    Simulation& sb = *B.sim;
    Print("diff {} {}:\n", A.name, B.name);
    const auto changes = DiffCases(A.c, B.c);
    if (changes.empty()) Print("settings: the same\n");
    for (const KeyChange& k : changes)
        Print("setting {}: {} -> {}\n", k.path, ValueText(k.before), ValueText(k.after));
    const auto row = [&](const std::string& what, double x, double y, const std::string& unit) {
        Print("  {:<22} {:>14.6g} {:>14.6g} {:>14.6g}{}\n", what, x, y, y - x,
              unit.empty() ? "" : " " + unit);
    };
    Print("  {:<22} {:>14} {:>14} {:>14}\n", "", A.name, B.name, "difference");
    row("time", sa.Time(), sb.Time(), "s");
    row("step", static_cast<double>(sa.StepCount()), static_cast<double>(sb.StepCount()), "");
    const auto fa = Fronts(sa), fb = Fronts(sb);
    for (std::size_t k = 0; k < std::min(fa.size(), fb.size()); ++k)
        row("front " + fa[k].first, fa[k].second, fb[k].second, "m");
    row("suspended", static_cast<double>(sa.SuspendedVolume()),
        static_cast<double>(sb.SuspendedVolume()), "m^3/m");
    row("deposited", static_cast<double>(sa.DepositedVolume()),
        static_cast<double>(sb.DepositedVolume()), "m^3/m");
    if (sa.Time() != sb.Time())
        Print("note: the branches are at different times; the differences mix time and settings\n");

    const ParticleArrays& pa = sa.Particles();
    const ParticleArrays& pb = sb.Particles();
    std::unordered_map<std::int32_t, std::size_t> indexB;
    for (std::size_t j = 0; j < pb.Size(); ++j) indexB[pb.id[j]] = j;
    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    std::size_t unmatched = 0;
    for (std::size_t i = 0; i < pa.Size(); ++i) {
        const auto it = indexB.find(pa.id[i]);
        if (it == indexB.end() || pa.type[i] != pb.type[it->second]) {
            ++unmatched;
            continue;
        }
        if (pa.Type(i) == ParticleType::Fluid || pa.Type(i) == ParticleType::Wall)
            pairs.emplace_back(i, it->second);
    }
    if (unmatched > 0)
        Print("{} particle(s) differ in type (retired in one branch only) and are left out\n",
              unmatched);
    Print("largest difference over matching particles (by id):\n");
    std::vector<std::string> names;
    for (const FieldInfo& info : sa.Particles().Fields()) {
        const bool number = std::holds_alternative<std::vector<Real>*>(info.data) ||
                            std::holds_alternative<std::vector<Vec2>*>(info.data);
        if (number && info.kind == FieldKind::State) names.push_back(info.name);
    }
    for (const std::string& name : names) {
        const FieldData da = GetField(sa, name), db = GetField(sb, name);
        double worst = 0;
        std::size_t at = 0;
        for (const auto& [i, j] : pairs) {
            if (!Carries(pa, i, da.onWalls)) continue;
            const double d = da.vector ? static_cast<double>((da.vectors[i] - db.vectors[j]).norm())
                                       : std::abs(da.values[i] - db.values[j]);
            if (d > worst) {
                worst = d;
                at = i;
            }
        }
        if (worst == 0) {
            Print("  {:<21} identical\n", name);
        } else {
            Print("  {:<21} {:.4g}{} (particle {} at ({:.4g}, {:.4g}) m in {})\n", name, worst,
                  da.unit.empty() ? "" : " " + da.unit, pa.id[at],
                  static_cast<double>(pa.x[at].x()), static_cast<double>(pa.x[at].y()), A.name);
        }
    }
    Print("state hash {} {}, {} {}\n", A.name, HashText(sa.StateHash()), B.name,
          HashText(sb.StateHash()));
}

}  // namespace nigori::shell

/// [[inlet]]: segments through which fluid enters the domain at a prescribed speed (issue 17
/// item 4). A state table: the inlet's buffer is part of the particle set.
#include <fmt/format.h>

#include <cmath>

#include "case/keys/builders.h"
#include "case/keys/tables.h"
#include "core/geometry.h"

namespace nigori::casekeys {

void AddInletBlockKeys(std::vector<KeyDef>& keys) {
    KeyDef name =
        Text("inlet[].name", "label used in messages", NIGORI_FIELD(c.sim.inlets[i].name));
    name.defaultText = "\"inlet<index>\" (index from 0)";  // InletBlockDef().finish
    keys.push_back(name);
    KeyDef points = Segment(
        "inlet[].points",
        "the inlet segment [a, b], walked with the fluid on its left (as a "
        "wall): fluid enters through it, from a buffer of particles behind "
        "it (on its right) that moves in at the inflow speed",
        [](auto& c, std::size_t i) { return std::tie(c.sim.inlets[i].a, c.sim.inlets[i].b); });
    points.allowedText =
        "exactly 2 points at least one spacing apart; the buffer (kernel-support deep, behind "
        "the segment) clear of walls and fluid blocks and inside the domain";
    keys.push_back(points);

    KeyDef velocity = Number("inlet[].velocity", "m/s", GreaterThan(0),
                             "inflow speed normal to the segment (or give inlet[].flux)",
                             NIGORI_FIELD(c.sim.inlets[i].velocity));
    velocity.defaultText = "from inlet[].flux";
    velocity.allowedText = "give velocity or flux, not both";
    velocity.get = [](const Case& c, std::size_t i) -> std::optional<KeyValue> {
        if (c.sim.inlets[i].velocity <= 0) return std::nullopt;
        return Some<Real>(c.sim.inlets[i].velocity);
    };
    velocity.unsetNote = "from inlet[].flux";
    keys.push_back(velocity);
    KeyDef flux = Number("inlet[].flux", "m^2/s", GreaterThan(0),
                         "volume flux per metre of span: the speed is flux / (n d0), n the "
                         "buffer's columns (the segment's length in spacings, rounded)",
                         NIGORI_FIELD(c.sim.inlets[i].flux));
    flux.defaultText = "from inlet[].velocity";
    flux.allowedText = "give velocity or flux, not both";
    flux.get = [](const Case& c, std::size_t i) -> std::optional<KeyValue> {
        if (c.sim.inlets[i].flux <= 0) return std::nullopt;
        return Some<Real>(c.sim.inlets[i].flux);
    };
    flux.unsetNote = "from inlet[].velocity";
    keys.push_back(flux);
    keys.push_back(Number("inlet[].concentration", "", Interval(0, true, 1, false),
                          "sediment volume fraction C of the inflow (split over the grain-size "
                          "classes by their fractions, as a fluid block's)",
                          NIGORI_FIELD(c.sim.inlets[i].concentration)));
    keys.push_back(DensityOrWater("inlet[].density",
                                  "density of the inflow's carrier fluid (before the sediment's "
                                  "share): e.g. salt water",
                                  NIGORI_FIELD(c.sim.inlets[i].density)));
    keys.push_back(Number("inlet[].start", "s", AtLeast(0),
                          "when the inflow starts (before, the buffer is a closed wall)",
                          NIGORI_FIELD(c.sim.inlets[i].start)));
    KeyDef stop = Number("inlet[].stop", "s", AtLeast(0),
                         "when the inflow stops (the buffer is a closed wall after)",
                         NIGORI_FIELD(c.sim.inlets[i].stop));
    stop.defaultText = "none (never)";
    stop.allowedText = "after inlet[].start";
    stop.get = [](const Case& c, std::size_t i) -> std::optional<KeyValue> {
        if (c.sim.inlets[i].stop < 0) return std::nullopt;
        return Some<Real>(c.sim.inlets[i].stop);
    };
    stop.unsetNote = "none (never)";
    keys.push_back(stop);
    keys.push_back(Number("inlet[].ramp", "s", AtLeast(0),
                          "the speed rises linearly from 0 over this time after start (0: at "
                          "once)",
                          NIGORI_FIELD(c.sim.inlets[i].ramp)));
}

/// Buffer particles an inlet may have: 5e7, as many as a fluid block's formulas are checked
/// for (fluid.cpp); a longer segment is a mistyped point, not a case that fits a machine.
constexpr double MaxInletBuffer = 5e7;

void FinishInlets(const Case& c, const KeyContext& ctx) {
    const SimulationSettings& s = c.sim;
    const Real d0 = s.particles.spacing;
    const Real re = 2 * s.particles.smoothingRatio * d0;
    const int layers = InletLayers(re, d0);
    for (std::size_t k = 0; k < s.inlets.size(); ++k) {
        const InletSettings& in = s.inlets[k];
        const auto path = [&](const char* key) { return ValuePath("inlet", true, k, key); };
        const bool hasVelocity = ctx.Given(path("velocity")), hasFlux = ctx.Given(path("flux"));
        if (hasVelocity == hasFlux)
            ctx.Fail(path(hasVelocity ? "flux" : "points"),
                     hasVelocity ? "give inlet[].velocity or inlet[].flux, not both"
                                 : "give the inflow as inlet[].velocity (m/s) or inlet[].flux "
                                   "(m^2/s)");
        if (in.stop >= 0 && in.stop <= in.start)
            ctx.Fail(path("stop"),
                     fmt::format("is not after inlet[].start ({} s)", FormatReal(in.start)));
        if (s.pressure.wall != WallPressure::Extrapolated)
            ctx.Fail(path("points"),
                     "an inlet's buffer takes the extrapolated boundary pressure: it needs "
                     "pressure.wall = \"extrapolated\" (the default)");
        const Real len = (in.b - in.a).norm();
        if (len < d0)
            ctx.Fail(path("points"),
                     fmt::format("the segment is {} m long, shorter than one particle spacing "
                                 "({} m): no column of buffer fits",
                                 FormatReal(len), FormatReal(d0)));
        // Counted before the buffer is made: a mistyped coordinate must not allocate it.
        const double buffer = std::floor(static_cast<double>(len / d0) + 0.5) * layers;
        if (!(buffer <= MaxInletBuffer)) {
            ctx.Fail(path("points"),
                     fmt::format("the segment is {} m long: its buffer would hold {:.3g} "
                                 "particles ({} rows at {} m), more than the {:.3g} an inlet "
                                 "may have: check the points, or raise particles.spacing",
                                 FormatReal(len), buffer, layers, FormatReal(d0), MaxInletBuffer));
        }
        const Vec2 nrm = in.Normal();
        for (int a = 0; a < 2; ++a) {
            if (!(a == 0 ? s.domain.periodicX : s.domain.periodicY) || std::abs(nrm[a]) < 1e-9)
                continue;
            ctx.Fail(path("points"),
                     fmt::format("the inflow has a component along the periodic axis {}: an "
                                 "inlet may only face across a periodic domain",
                                 a == 0 ? "x" : "y"));
        }
        // The buffer's sites, and the points just in front of the segment.
        const std::vector<Vec2> sites = InletBufferSites(s, k);
        const Vec2 mid = Real(0.5) * (in.a + in.b);
        for (std::size_t w = 0; w < s.walls.size(); ++w) {
            const WallPolyline& wall = s.walls[w];
            for (const Vec2& pt : sites) {
                Vec2 q, wn;
                bool beyond = false;
                NearestOnWall(wall, pt, q, wn, &beyond);
                if (beyond) continue;
                const Real dist = (pt - q).norm();
                const bool behind = (pt - q).dot(wn) < 0 && dist < (layers + 1) * d0;
                if (dist < Real(0.45) * d0 || behind)
                    ctx.Fail(path("points"),
                             fmt::format("its buffer (the {} rows behind the segment, on its "
                                         "right) overlaps wall '{}' at {}: move the inlet to an "
                                         "opening of the wall, or walk it the other way",
                                         layers, wall.name, Vec2Text(pt)));
            }
            // Facing a wall's solid side: the fluid side of the segment is inside a wall.
            Vec2 q, wn;
            bool beyond = false;
            const Vec2 front = mid + Real(0.5) * d0 * nrm;
            NearestOnWall(wall, front, q, wn, &beyond);
            if (!beyond && (front - q).dot(wn) < 0 && (front - q).norm() < (layers + 1) * d0)
                ctx.Fail(path("points"),
                         fmt::format("faces the wrong way: its fluid side (the left, walking "
                                     "from a to b) is inside wall '{}'",
                                     wall.name));
        }
        for (std::size_t b = 0; b < s.fluidBlocks.size(); ++b) {
            const FluidBlock& blk = s.fluidBlocks[b];
            for (const Vec2& pt : sites) {
                if (pt.x() <= blk.lower.x() || pt.x() >= blk.upper.x() || pt.y() <= blk.lower.y() ||
                    pt.y() >= blk.upper.y())
                    continue;
                if (!blk.polygon.empty() && !InsidePolygon(blk.polygon, pt)) continue;
                ctx.Fail(path("points"),
                         fmt::format("faces the wrong way, or sits inside fluid: fluid block "
                                     "'{}' fills its buffer at {} (the buffer lies behind the "
                                     "segment, on its right walking from a to b)",
                                     blk.name, Vec2Text(pt)));
            }
        }
        if (!s.domain.automatic) {
            for (const Vec2& pt : sites) {
                if ((pt.array() >= s.domain.lower.array()).all() &&
                    (pt.array() <= s.domain.upper.array()).all())
                    continue;
                ctx.Fail(path("points"),
                         fmt::format("its buffer reaches {}, outside the domain {} to {}: the "
                                     "buffer ({} rows behind the segment) must lie inside it",
                                     Vec2Text(pt), Vec2Text(s.domain.lower),
                                     Vec2Text(s.domain.upper), layers));
            }
        }
    }
}

BlockDef InletBlockDef() {
    BlockDef inlet;
    inlet.table = "inlet";
    inlet.count = [](const Case& c) { return c.sim.inlets.size(); };
    inlet.append = [](Case& c) { c.sim.inlets.emplace_back(); };
    inlet.finish = [](Case& c, std::size_t i, const KeyContext& ctx) {
        if (!ctx.Given(ValuePath("inlet", true, i, "name")))
            c.sim.inlets[i].name = fmt::format("inlet{}", i);
    };
    return inlet;
}

}  // namespace nigori::casekeys

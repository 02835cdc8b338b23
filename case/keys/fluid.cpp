/// [[fluid]]: rectangles filled with fluid particles (a state table: see StateTables()).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "case/keys/builders.h"
#include "case/keys/tables.h"
#include "core/expression.h"
#include "core/geometry.h"

namespace nigori::casekeys {

namespace {

/// "" if text parses as a formula of x, y, t, else the message with the position in it.
std::string FormulaProblem(const std::string& text) {
    try {
        const Expression e(text);
    } catch (const ExpressionError& e) {
        return e.Position() >= 0 ? fmt::format("\"{}\" does not parse at position {} (from 1): {}",
                                               text, e.Position() + 1, e.what())
                                 : fmt::format("\"{}\" does not parse: {}", text, e.what());
    }
    return "";
}

/// fluid[].box: [x0, y0, x1, y1], stored as the block's lower and upper corners.
KeyDef BoxKey() {
    KeyDef box = Base("fluid[].box", KeyType::Box, "m",
                      "rectangle filled with fluid particles: lower-left and upper-right corner");
    box.defaultText = "required unless polygon is given";
    box.allowedText = "x1 > x0, y1 > y0";
    box.check = [](const Case&, std::size_t, const KeyValue& v) -> std::string {
        const auto& b = std::get<Box>(v);
        if (b[2] > b[0] && b[3] > b[1]) {
            return "";
        }
        return "needs x1 > x0 and y1 > y0 in [x0, y0, x1, y1]";
    };
    box.set = [](Case& c, std::size_t i, const KeyValue& v) {
        const auto& b = std::get<Box>(v);
        c.sim.fluidBlocks[i].lower = Vec2(b[0], b[1]);
        c.sim.fluidBlocks[i].upper = Vec2(b[2], b[3]);
    };
    box.get = [](const Case& c, std::size_t i) -> std::optional<KeyValue> {
        const auto& f = c.sim.fluidBlocks[i];
        if (!f.polygon.empty()) return std::nullopt;  // the polygon's bounding box
        return Some<Box>(Box{f.lower.x(), f.lower.y(), f.upper.x(), f.upper.y()});
    };
    box.unsetNote = "the polygon's";
    return box;
}

/// fluid[].polygon: a simple polygon, its bounding box stored as lower and upper.
KeyDef PolygonKey() {
    KeyDef poly = Base("fluid[].polygon", KeyType::Points, "m",
                       "simple polygon filled with fluid particles (instead of box; the last "
                       "point joins the first)");
    poly.defaultText = "none";
    poly.allowedText = "at least 3 points; not self-intersecting; not with box";
    poly.check = [](const Case&, std::size_t, const KeyValue& v) -> std::string {
        const auto& p = std::get<std::vector<Vec2>>(v);
        if (p.size() < 3) return fmt::format("has {} points; a polygon needs at least 3", p.size());
        if (const int a = PolygonSelfIntersection(p); a >= 0)
            return fmt::format(
                "is self-intersecting: its edge from point {} to point {} crosses "
                "another edge",
                a, (static_cast<std::size_t>(a) + 1) % p.size());
        return "";
    };
    poly.set = [](Case& c, std::size_t i, const KeyValue& v) {
        FluidBlock& f = c.sim.fluidBlocks[i];
        f.polygon = std::get<std::vector<Vec2>>(v);
        f.lower = f.upper = f.polygon[0];
        for (const Vec2& q : f.polygon) {
            f.lower = f.lower.cwiseMin(q);
            f.upper = f.upper.cwiseMax(q);
        }
    };
    poly.get = [](const Case& c, std::size_t i) -> std::optional<KeyValue> {
        const auto& f = c.sim.fluidBlocks[i];
        if (f.polygon.empty()) return std::nullopt;
        return Some<std::vector<Vec2>>(f.polygon);
    };
    poly.unsetNote = "none (the box)";
    return poly;
}

/// fluid[].below: a formula y_max(x).
KeyDef BelowKey() {
    KeyDef below = Text("fluid[].below",
                        "only the lattice points with y below this formula of x (and y, t = 0; "
                        "pi), e.g. \"0.5 + 0.01*cos(pi*x/2)\": a shaped free surface",
                        NIGORI_FIELD(c.sim.fluidBlocks[i].below));
    below.defaultText = "none";
    below.allowedText = "a formula (muparser syntax)";
    below.check = [](const Case&, std::size_t, const KeyValue& v) {
        return FormulaProblem(std::get<std::string>(v));
    };
    below.get = [](const Case& c, std::size_t i) -> std::optional<KeyValue> {
        if (c.sim.fluidBlocks[i].below.empty()) return std::nullopt;
        return Some<std::string>(c.sim.fluidBlocks[i].below);
    };
    below.unsetNote = "none";
    return below;
}

/// fluid[].velocity: [u, v], numbers or formulas of x and y.
KeyDef VelocityKey() {
    KeyDef v = Base("fluid[].velocity", KeyType::Formulas2, "m/s",
                    "initial velocity [u, v] of the block's particles: numbers, or formulas of "
                    "x and y, e.g. [\"sin(pi*x)*cos(pi*y)\", \"-cos(pi*x)*sin(pi*y)\"]");
    v.defaultText = "[0.0, 0.0]";
    v.allowedText = "numbers or formulas (muparser syntax)";
    v.check = [](const Case&, std::size_t, const KeyValue& value) -> std::string {
        for (const std::string& f : std::get<Formulas>(value))
            if (std::string p = FormulaProblem(f); !p.empty()) return p;
        return "";
    };
    v.set = [](Case& c, std::size_t i, const KeyValue& value) {
        c.sim.fluidBlocks[i].velocity = std::get<Formulas>(value);
    };
    v.get = [](const Case& c, std::size_t i) -> std::optional<KeyValue> {
        Formulas f = c.sim.fluidBlocks[i].velocity;
        for (std::string& k : f)
            if (k.empty()) k = "0.0";
        return Some<Formulas>(f);
    };
    return v;
}

/// fluid[].concentration: a number in [0, 1), or a formula of x and y.
KeyDef ConcentrationKey() {
    KeyDef c = Base("fluid[].concentration", KeyType::Formula, "",
                    "initial sediment volume fraction C (a number, or a formula of x and y); "
                    "the particle density becomes density + (sediment.rho_s - water.density) C");
    c.range = Interval(0, true, 1, false);
    c.allowedText = "a formula's values must lie in [0, 1) too";
    c.check = [](const Case&, std::size_t, const KeyValue& v) -> std::string {
        if (const auto* text = std::get_if<std::string>(&v)) return FormulaProblem(*text);
        return "";
    };
    c.set = [](Case& cs, std::size_t i, const KeyValue& v) {
        FluidBlock& f = cs.sim.fluidBlocks[i];
        if (const auto* text = std::get_if<std::string>(&v)) {
            f.concentrationExpr = *text;
            f.concentration = 0;
        } else {
            f.concentration = std::get<Real>(v);
            f.concentrationExpr.clear();
        }
    };
    c.get = [](const Case& cs, std::size_t i) -> std::optional<KeyValue> {
        const FluidBlock& f = cs.sim.fluidBlocks[i];
        if (!f.concentrationExpr.empty()) return Some<std::string>(f.concentrationExpr);
        return Some<Real>(f.concentration);
    };
    return c;
}

/// Every formula of block i is finite at every lattice point of its box (a division by zero
/// or a root of a negative number is refused there), and C in [0, 1).
void CheckBlockFormulas(const Case& c, std::size_t i, const KeyContext& ctx) {
    const FluidBlock& f = c.sim.fluidBlocks[i];
    if (f.below.empty() && f.concentrationExpr.empty() && f.velocity[0].empty() &&
        f.velocity[1].empty())
        return;
    const Real d0 = c.sim.particles.spacing;
    const BlockFields fields(f);
    const auto ni = static_cast<std::int64_t>(std::floor((f.upper.x() - f.lower.x()) / d0 + 1e-6));
    const auto nj = static_cast<std::int64_t>(std::floor((f.upper.y() - f.lower.y()) / d0 + 1e-6));
    if (static_cast<double>(ni) * static_cast<double>(nj) > 5e7) return;  // EstimateParticles says
    const Expression below = f.below.empty() ? Expression("0") : Expression(f.below);
    for (std::int64_t j = 0; j < nj; ++j) {
        for (std::int64_t k = 0; k < ni; ++k) {
            const Vec2 pt = f.lower + Vec2((k + Real(0.5)) * d0, (j + Real(0.5)) * d0);
            const auto fail = [&](const char* key, const std::string& what) {
                ctx.Fail(ValuePath("fluid", true, i, key),
                         fmt::format("{} at the lattice point ({}, {}) of the block", what,
                                     FormatReal(pt.x()), FormatReal(pt.y())));
            };
            if (!f.below.empty() && !std::isfinite(below(pt.x(), pt.y())))
                fail("below", fmt::format("\"{}\" is not finite", f.below));
            if (!fields.Holds(pt)) continue;
            const Vec2 u = fields.Velocity(pt);
            if (!std::isfinite(u.x()) || !std::isfinite(u.y()))
                fail("velocity", "the velocity is not finite");
            if (fields.concentration) {
                const Real cv = (*fields.concentration)(pt.x(), pt.y());
                if (!(cv >= 0 && cv < 1))
                    fail("concentration", fmt::format("\"{}\" is {}, outside [0, 1),",
                                                      f.concentrationExpr, FormatReal(cv)));
            }
        }
    }
}

}  // namespace

void AddFluidBlockKeys(std::vector<KeyDef>& keys) {
    KeyDef name = Text("fluid[].name", "label used in messages and outputs",
                       NIGORI_FIELD(c.sim.fluidBlocks[i].name));
    name.defaultText = "\"fluid<index>\" (index from 0)";  // FluidBlockDef().finish
    keys.push_back(name);

    keys.push_back(BoxKey());
    keys.push_back(PolygonKey());
    keys.push_back(BelowKey());

    keys.push_back(DensityOrWater("fluid[].density", "initial density of the block's particles",
                                  NIGORI_FIELD(c.sim.fluidBlocks[i].density)));

    keys.push_back(ConcentrationKey());
    keys.push_back(VelocityKey());
    keys.push_back(Integer("fluid[].limit", AtLeast(0),
                           "at most this many particles, taken row by row from the bottom (each "
                           "row from the left), so the block holds limit d0^2 of fluid; 0: all",
                           NIGORI_FIELD(c.sim.fluidBlocks[i].limit)));
}

BlockDef FluidBlockDef() {
    BlockDef fluid;
    fluid.table = "fluid";
    fluid.count = [](const Case& c) { return c.sim.fluidBlocks.size() - c.generated.fluid; };
    fluid.append = [](Case& c) { c.sim.fluidBlocks.emplace_back(); };
    fluid.finish = [](Case& c, std::size_t i, const KeyContext& ctx) {
        FluidBlock& f = c.sim.fluidBlocks[i];
        if (!ctx.Given(ValuePath("fluid", true, i, "name"))) {
            f.name = fmt::format("fluid{}", i);
        }
        if (!ctx.Given(ValuePath("fluid", true, i, "density"))) {
            f.density = c.sim.fluid.rho0;
        }
        const bool box = ctx.Given(ValuePath("fluid", true, i, "box"));
        const bool polygon = ctx.Given(ValuePath("fluid", true, i, "polygon"));
        if (!box && !polygon)
            ctx.Fail(ValuePath("fluid", true, i, "box"),
                     "missing (required); give box = [x0, y0, x1, y1] or polygon = [[x, y], ...]");
        if (box && polygon)
            ctx.Fail(ValuePath("fluid", true, i, "polygon"),
                     "is given with box; a block is a box or a polygon, not both");
        CheckBlockFormulas(c, i, ctx);
    };
    return fluid;
}

void FinishFluidBlocks(const Case& c, const KeyContext& ctx) {
    if (c.sim.fluidBlocks.empty()) {
        ctx.Fail("fluid", "at least one [[fluid]] block (or a [slope_tank]) is required");
    }
    // A block that keeps no particle: every lattice site of it lies in a wall's particle layers
    // or on a wall's solid side (a wall walked with the solid towards the fluid), as the
    // particle builder (core/geometry.cpp) decides. Such a case used to run to its end with no
    // fluid at all and exit 0.
    const Real d0 = c.sim.particles.spacing;
    for (std::size_t b = 0; b < c.sim.fluidBlocks.size(); ++b) {
        const FluidBlock& blk = c.sim.fluidBlocks[b];
        const double ni = std::floor((blk.upper.x() - blk.lower.x()) / d0 + 1e-6);
        const double nj = std::floor((blk.upper.y() - blk.lower.y()) / d0 + 1e-6);
        const std::string where =
            ValuePath("fluid", true, b, blk.polygon.empty() ? "box" : "polygon");
        if (!(ni >= 1 && nj >= 1)) {
            ctx.Fail(where,
                     fmt::format("keeps no particle: it is {:.4g} m wide and {:.4g} m high, "
                                 "less than one particle spacing (particles.spacing = "
                                 "{:.4g} m) in {}; make it larger or the spacing smaller",
                                 blk.upper.x() - blk.lower.x(), blk.upper.y() - blk.lower.y(), d0,
                                 ni >= 1   ? "height"
                                 : nj >= 1 ? "width"
                                           : "both"));
        }
        if (ni * nj > 5e6) continue;  // the particle count is checked elsewhere
        const BlockFields fields(blk);
        bool held = false, kept = false;
        std::vector<std::size_t> removedBy(c.sim.walls.size(), 0);
        for (std::int64_t j = 0; j < static_cast<std::int64_t>(nj) && !kept; ++j) {
            for (std::int64_t i = 0; i < static_cast<std::int64_t>(ni) && !kept; ++i) {
                const Vec2 pt = blk.lower + Vec2((i + Real(0.5)) * d0, (j + Real(0.5)) * d0);
                if (!fields.Holds(pt)) continue;
                held = true;
                const std::size_t w = WallKeepingOut(c.sim.walls, pt, d0);
                kept = w == c.sim.walls.size();
                if (!kept) ++removedBy[w];
            }
        }
        if (kept) continue;
        if (!held) {
            ctx.Fail(where, fmt::format("keeps no particle: no site of the lattice of spacing "
                                        "{:.4g} m (particles.spacing) lies inside it; make it "
                                        "larger or the spacing smaller",
                                        d0));
        }
        const std::size_t worst = static_cast<std::size_t>(
            std::max_element(removedBy.begin(), removedBy.end()) - removedBy.begin());
        const WallPolyline& wall = c.sim.walls[worst];
        const std::string wallName = wall.name.empty() ? fmt::format("wall[{}]", worst) : wall.name;
        ctx.Fail(where,
                 fmt::format("keeps no particle: every lattice site of it lies within 0.45 d0 of "
                             "a wall or on a wall's solid side ({} of them behind wall '{}', whose "
                             "solid_side is \"{}\"); walk that wall with the fluid on its left "
                             "(solid_side = \"right\", the default) or the other way, or move "
                             "the block",
                             removedBy[worst], wallName, wall.solidOnRight ? "right" : "left"));
    }
}

}  // namespace nigori::casekeys

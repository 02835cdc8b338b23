/// [[wall]]: polylines along the fluid-facing wall surface (a state table: see StateTables()).
#include <fmt/format.h>

#include <charconv>
#include <cmath>

#include "case/keys/builders.h"
#include "case/keys/tables.h"
#include "core/expression.h"
#include "core/wall_motion.h"

namespace nigori::casekeys {

namespace {

/// wall[].points: at least two vertices, no two consecutive ones equal.
KeyDef PointsKey() {
    KeyDef points = Base("wall[].points", KeyType::Points, "m",
                         "vertices of the fluid-facing wall surface, in order");
    points.required = true;
    points.defaultText = "required";
    points.allowedText = "at least 2 points; consecutive points differ";
    points.check = [](const Case&, std::size_t, const KeyValue& v) -> std::string {
        const auto& p = std::get<std::vector<Vec2>>(v);
        if (p.size() < 2) {
            return fmt::format("needs at least 2 points, got {}", p.size());
        }
        for (std::size_t k = 1; k < p.size(); ++k) {
            if (p[k] == p[k - 1]) {
                return fmt::format("points {} and {} are both {}; consecutive points must differ",
                                   k - 1, k, Vec2Text(p[k]));
            }
        }
        return "";
    };
    points.set = [](Case& c, std::size_t i, const KeyValue& v) {
        c.sim.walls[i].points = std::get<std::vector<Vec2>>(v);
    };
    points.get = [](const Case& c, std::size_t i) -> std::optional<KeyValue> {
        return Some<std::vector<Vec2>>(c.sim.walls[i].points);
    };
    return points;
}

/// wall[].motion.velocity: [u, v], numbers (a constant velocity) or formulas of t.
KeyDef MotionVelocityKey() {
    KeyDef v = Base("wall[].motion.velocity", KeyType::Formulas2, "m/s",
                    "the wall's rigid translation velocity from motion.start to motion.stop "
                    "(e.g. a gate that lifts): numbers, or formulas of the time t (s), e.g. "
                    "[0, \"1.5*min(t/0.05, 1)\"] for a gate that accelerates for 50 ms; [0, 0]: "
                    "fixed");
    v.defaultText = "[0.0, 0.0]";
    v.allowedText = "numbers or formulas of t (muparser syntax); the path inside the domain";
    // A component that reads as a number whole: its value, else the formula's text.
    const auto number = [](const std::string& t, double& value) {
        const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), value);
        return ec == std::errc() && end == t.data() + t.size() && std::isfinite(value);
    };
    v.check = [number](const Case&, std::size_t, const KeyValue& value) -> std::string {
        for (const std::string& f : std::get<Formulas>(value)) {
            double x = 0;
            if (number(f, x)) continue;
            try {
                const Expression e(f);
            } catch (const ExpressionError& e) {
                return e.Position() >= 0
                           ? fmt::format("\"{}\" does not parse at position {} (from 1): {}", f,
                                         e.Position() + 1, e.what())
                           : fmt::format("\"{}\" does not parse: {}", f, e.what());
            }
        }
        return "";
    };
    v.set = [number](Case& c, std::size_t i, const KeyValue& value) {
        WallMotion& m = c.sim.walls[i].motion;
        const Formulas& f = std::get<Formulas>(value);
        for (int k = 0; k < 2; ++k) {
            double x = 0;
            const bool isNumber = number(f[static_cast<std::size_t>(k)], x);
            m.velocity[k] = isNumber ? static_cast<Real>(x) : Real(0);
            m.velocityFormula[static_cast<std::size_t>(k)] =
                isNumber ? std::string() : f[static_cast<std::size_t>(k)];
        }
    };
    v.get = [](const Case& c, std::size_t i) -> std::optional<KeyValue> {
        const WallMotion& m = c.sim.walls[i].motion;
        Formulas f;
        for (int k = 0; k < 2; ++k) {
            const std::string& text = m.velocityFormula[static_cast<std::size_t>(k)];
            f[static_cast<std::size_t>(k)] = text.empty() ? FormatReal(m.velocity[k]) : text;
        }
        return Some<Formulas>(f);
    };
    return v;
}

}  // namespace

void AddWallBlockKeys(std::vector<KeyDef>& keys) {
    KeyDef name = Text("wall[].name", "label used in messages", NIGORI_FIELD(c.sim.walls[i].name));
    name.defaultText = "\"wall<index>\" (index from 0)";  // WallBlockDef().finish
    keys.push_back(name);
    keys.push_back(PointsKey());
    keys.push_back(Choice<bool>(
        "wall[].solid_side", "side of the polyline the solid lies on, seen along the points",
        {{"right", true}, {"left", false}}, NIGORI_FIELD(c.sim.walls[i].solidOnRight)));
    KeyDef slip = Choice<WallSlip>(
        "wall[].slip",
        "tangential condition in the viscous operator: no_slip (ghost velocities, see "
        "scheme.wall_velocity) or free_slip (no wall shear); the wall pressure is the same",
        {{"no_slip", WallSlip::NoSlip}, {"free_slip", WallSlip::FreeSlip}},
        NIGORI_FIELD(c.sim.walls[i].slip));
    slip.outsideState = true;  // the viscous operator only: a branch may switch it
    keys.push_back(slip);
    keys.push_back(MotionVelocityKey());
    keys.push_back(Number("wall[].motion.start", "s", AtLeast(0), "when the wall starts moving",
                          NIGORI_FIELD(c.sim.walls[i].motion.start)));
    KeyDef stop = Number("wall[].motion.stop", "s", AtLeast(0),
                         "when it stops (not given: it moves to the end of the run)",
                         NIGORI_FIELD(c.sim.walls[i].motion.stop));
    stop.defaultText = "none (never)";
    stop.allowedText = "after motion.start";
    stop.get = [](const Case& c, std::size_t i) -> std::optional<KeyValue> {
        if (c.sim.walls[i].motion.stop < 0) return std::nullopt;
        return Some<Real>(c.sim.walls[i].motion.stop);
    };
    stop.unsetNote = "none (never)";
    keys.push_back(stop);
}

void FinishWallMotion(const Case& c, const KeyContext& ctx) {
    const Real end = c.sim.time.end;
    for (std::size_t i = 0; i < c.sim.walls.size(); ++i) {
        const WallMotion& m = c.sim.walls[i].motion;
        if (!m.Moves()) continue;
        if (m.stop >= 0 && m.stop <= m.start)
            ctx.Fail(ValuePath("wall", true, i, "motion.stop"),
                     fmt::format("is not after motion.start ({} s)", FormatReal(m.start)));
        ForEachPathSample(m, end, [&](Real t, const Vec2& d) {
            for (const Vec2& q : c.sim.walls[i].points) {
                const Vec2 at = q + d;
                if (!at.allFinite())
                    ctx.Fail(ValuePath("wall", true, i, "motion.velocity"),
                             fmt::format("is not finite at t = {} s (a division by zero?)",
                                         FormatReal(t)));
                // The automatic domain covers the path.
                if (!c.sim.domain.automatic && ((at.array() < c.sim.domain.lower.array()).any() ||
                                                (at.array() > c.sim.domain.upper.array()).any()))
                    ctx.Fail(
                        ValuePath("wall", true, i, "motion.velocity"),
                        fmt::format("moves the wall out of the domain: its point {} is at {} "
                                    "by t = {} s (domain {} to {})",
                                    Vec2Text(q), Vec2Text(at), FormatReal(t),
                                    Vec2Text(c.sim.domain.lower), Vec2Text(c.sim.domain.upper)));
            }
        });
    }
}

BlockDef WallBlockDef() {
    BlockDef wall;
    wall.table = "wall";
    wall.count = [](const Case& c) { return c.sim.walls.size() - c.generated.walls; };
    wall.append = [](Case& c) { c.sim.walls.emplace_back(); };
    wall.finish = [](Case& c, std::size_t i, const KeyContext& ctx) {
        if (!ctx.Given(ValuePath("wall", true, i, "name"))) {
            c.sim.walls[i].name = fmt::format("wall{}", i);
        }
    };
    return wall;
}

}  // namespace nigori::casekeys

/// [[wall]]: polylines along the fluid-facing wall surface (a state table: see StateTables()).
#include <fmt/format.h>

#include "case/keys/builders.h"
#include "case/keys/tables.h"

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
    keys.push_back(Point("wall[].motion.velocity", "m/s",
                         "the wall's rigid translation velocity from motion.start to "
                         "motion.stop (e.g. a gate that lifts); [0, 0]: fixed",
                         NIGORI_FIELD(c.sim.walls[i].motion.velocity)));
    keys.push_back(Number("wall[].motion.start", "s", AtLeast(0), "when the wall starts moving",
                          NIGORI_FIELD(c.sim.walls[i].motion.start)));
    KeyDef stop = Number("wall[].motion.stop", "s", AtLeast(0),
                         "when it stops (not given: it moves to the end of the run)",
                         NIGORI_FIELD(c.sim.walls[i].motion.stop));
    stop.defaultText = "none (never)";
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
        if (c.sim.domain.automatic) continue;  // the automatic domain covers the path
        const Vec2 d = m.Displacement(end);
        for (const Vec2& q : c.sim.walls[i].points) {
            const Vec2 at = q + d;
            if ((at.array() < c.sim.domain.lower.array()).any() ||
                (at.array() > c.sim.domain.upper.array()).any())
                ctx.Fail(ValuePath("wall", true, i, "motion.velocity"),
                         fmt::format("moves the wall out of the domain: its point {} is at {} "
                                     "by t = {} s (domain {} to {})",
                                     Vec2Text(q), Vec2Text(at), FormatReal(end),
                                     Vec2Text(c.sim.domain.lower), Vec2Text(c.sim.domain.upper)));
        }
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

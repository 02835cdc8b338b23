/// [slope_tank]: a release down a slope into a tank (a state table: see StateTables());
/// case/slope_tank.h makes the geometry. Any key given switches it on; without one the keys
/// are not written back.
#include "case/slope_tank.h"

#include "case/keys/builders.h"
#include "case/keys/tables.h"

namespace nigori::casekeys {

namespace {

/// d as a slope tank key: setting it switches the tank on, its default is that of an enabled
/// tank, and it is written back only for an enabled one.
KeyDef TankKey(KeyDef d) {
    Case on;
    on.slopeTank.enabled = true;
    d.describesState = true;
    const auto set = d.set;
    d.set = [set](Case& c, std::size_t i, const KeyValue& v) {
        c.slopeTank.enabled = true;
        set(c, i, v);
    };
    const auto get = d.get;
    d.defaultText = FormatValue(*get(on, 0));
    d.unsetNote = "no [slope_tank]: walls and fluid come from [[wall]] and [[fluid]]";
    d.get = [get](const Case& c, std::size_t i) -> std::optional<KeyValue> {
        if (!c.slopeTank.enabled) return std::nullopt;
        return get(c, i);
    };
    return d;
}

}  // namespace

void AddSlopeTankKeys(std::vector<KeyDef>& keys) {
    const auto add = [&](KeyDef d) { keys.push_back(TankKey(std::move(d))); };
    add(Number("slope_tank.slope_angle", "deg", Interval(0, false, 90, false),
               "angle of the slope to the horizontal [assumed]",
               NIGORI_FIELD(c.slopeTank.slopeAngle)));
    add(Number("slope_tank.slope_length_above_water", "m", GreaterThan(0),
               "length along the slope from the shoreline up to the back wall of the release "
               "box [assumed]",
               NIGORI_FIELD(c.slopeTank.slopeLengthAboveWater)));
    add(Number("slope_tank.release_length", "m", GreaterThan(0),
               "horizontal length of the release box, from its back wall to the gate [assumed]",
               NIGORI_FIELD(c.slopeTank.releaseLength)));
    add(Number("slope_tank.release_volume", "m^3/m", GreaterThan(0),
               "volume of turbid water released, per metre width [McLeod et al. 1999]",
               NIGORI_FIELD(c.slopeTank.releaseVolume)));
    add(Number("slope_tank.release_density", "kg/m^3", GreaterThan(0),
               "density of the turbid water; C0 = (release_density - water.density) / "
               "(sediment.rho_s - water.density) [McLeod et al. 1999]",
               NIGORI_FIELD(c.slopeTank.releaseDensity)));
    add(Choice<ReleaseFill>(
        "slope_tank.release_fill",
        "mass: C is set so that the released grain mass is exactly release_volume C0 rho_s "
        "(the particle volume is release_volume to within d0^2 / 2); concentration: C = C0, "
        "the mass follows the particle volume",
        {{"mass", ReleaseFill::Mass}, {"concentration", ReleaseFill::Concentration}},
        NIGORI_FIELD(c.slopeTank.releaseFill)));
    add(Number("slope_tank.water_depth", "m", GreaterThan(0),
               "still-water depth over the tank floor [assumed]",
               NIGORI_FIELD(c.slopeTank.waterDepth)));
    add(Number("slope_tank.tank_length", "m", GreaterThan(0),
               "horizontal distance from the shoreline to the end wall [assumed]",
               NIGORI_FIELD(c.slopeTank.tankLength)));
    add(Number("slope_tank.freeboard", "m", AtLeast(0),
               "height of the end wall above the still-water surface [assumed]",
               NIGORI_FIELD(c.slopeTank.freeboard)));
    KeyDef gate = Text("slope_tank.gate",
                       "how the gate of the release box opens: instant (removed at t = 0) "
                       "[assumed]",
                       NIGORI_FIELD(c.slopeTank.gate));
    gate.choices = {"instant"};
    add(gate);
}

void FinishSlopeTank(Case& c, const KeyContext& ctx) {
    if (c.slopeTank.enabled) {
        if (const std::string problem = BuildSlopeTank(c); !problem.empty()) {
            ctx.Fail("slope_tank", problem);
        }
    }
}

}  // namespace nigori::casekeys

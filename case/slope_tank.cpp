#include "case/slope_tank.h"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

namespace nigori {

Real SlopeTankSettings::Tan() const { return std::tan(slopeAngle * std::numbers::pi / 180); }
Real SlopeTankSettings::ToeX() const { return waterDepth / Tan(); }
Real SlopeTankSettings::BackX() const {
    return -slopeLengthAboveWater * std::cos(slopeAngle * std::numbers::pi / 180);
}

std::string BuildSlopeTank(Case& c) {
    const SlopeTankSettings& t = c.slopeTank;
    const Real d0 = c.sim.particles.spacing;
    const Real tan = t.Tan();
    const Real xBack = t.BackX();
    const Real yBack = -xBack * tan;
    const Real xGate = xBack + t.releaseLength;
    const Real xToe = t.ToeX();
    if (xGate > 0)
        return fmt::format(
            "the release box reaches past the shoreline: release_length {} m is more than the "
            "horizontal extent {:.4g} m of slope_length_above_water; shorten it or lengthen "
            "the slope",
            t.releaseLength, -xBack);
    if (t.tankLength < xToe + 10 * d0)
        return fmt::format(
            "tank_length {} m leaves no floor: the slope reaches the floor at x = {:.4g} m "
            "(water_depth / tan(slope_angle)); make the tank longer than that plus 10 "
            "particle spacings",
            t.tankLength, xToe);
    const Real rhoL = c.sim.fluid.rho0, rhoS = c.sim.sediment.rhoS;
    const Real c0 = (t.releaseDensity - rhoL) / (rhoS - rhoL);
    if (!(c0 > 0 && c0 < 1))
        return fmt::format(
            "release_density {} kg/m^3 gives C0 = {:.4g}, outside (0, 1): it must lie between "
            "water.density ({}) and sediment.rho_s ({})",
            t.releaseDensity, c0, rhoL, rhoS);
    const int count = static_cast<int>(std::lround(t.releaseVolume / (d0 * d0)));
    if (count < 1)
        return fmt::format("release_volume {} m^3/m is less than one particle (d0^2 = {} m^2)",
                           t.releaseVolume, d0 * d0);

    // Release box: from the slope under the gate up past the level that holds the volume
    // (rows fill from the bottom, so the limit makes the volume exact).
    const Real yLow = -xGate * tan;
    const Real yMean = -(xBack + xGate) / 2 * tan;
    const Real yTop = yMean + t.releaseVolume / t.releaseLength;
    FluidBlock release;
    release.name = "release";
    release.lower = Vec2(xBack, yLow);
    release.upper = Vec2(xGate, yTop + (yBack - yLow) + 4 * d0);
    release.density = rhoL;
    release.limit = count;
    release.concentration =
        t.releaseFill == ReleaseFill::Mass ? c0 * t.releaseVolume / (count * d0 * d0) : c0;
    if (!(release.concentration < 1))
        return fmt::format("release_volume {} m^3/m at d0 = {} m gives C >= 1", t.releaseVolume,
                           d0);
    FluidBlock ambient;
    ambient.name = "ambient";
    ambient.lower = Vec2(0, -t.waterDepth);
    ambient.upper = Vec2(t.tankLength, 0);
    ambient.density = rhoL;

    WallPolyline tank;
    tank.name = "slope_tank";
    tank.points = {Vec2(xBack, release.upper.y() + Real(0.05)), Vec2(xBack, yBack),
                   Vec2(xToe, -t.waterDepth), Vec2(t.tankLength, -t.waterDepth),
                   Vec2(t.tankLength, t.freeboard)};

    c.sim.fluidBlocks.push_back(release);
    c.sim.fluidBlocks.push_back(ambient);
    c.generated.fluid = 2;
    c.sim.walls.push_back(tank);
    c.generated.walls = 1;
    const auto addProbe = [&](const std::string& name, Vec2 range) {
        for (const ProbeSettings& p : c.sim.probes)
            if (p.name == name) return;
        ProbeSettings p;
        p.kind = ProbeKind::Deposit;
        p.name = name;
        p.xRange = range;
        c.sim.probes.push_back(p);
        ++c.generated.probes;
    };
    addProbe("slope_deposit_mass", Vec2(-1e30, xToe));
    addProbe("floor_deposit_mass", Vec2(xToe, 1e30));
    return "";
}

}  // namespace nigori

#include "energy_budget.h"

#include "stage_context.h"

namespace nigori {

MechanicalEnergy MeasureMechanicalEnergy(const ParticleArrays& p, Real d0, const Vec2& g,
                                         Real rho0) {
    const double v0 = double(d0) * double(d0);
    const double gx = g.x(), gy = g.y();
    double pe = 0, ke = 0, buoyant = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (!IsFluidType(p.type[i])) continue;
        const double m = v0 * double(p.rho[i]);
        const double ux = p.u[i].x(), uy = p.u[i].y();
        const double gr = gx * double(p.x[i].x()) + gy * double(p.x[i].y());
        pe -= m * gr;
        buoyant -= v0 * (double(p.rho[i]) - double(rho0)) * gr;
        ke += 0.5 * m * (ux * ux + uy * uy);
    }
    return {pe, ke, buoyant};
}

PredictorEnergy MeasurePredictor(const ParticleArrays& p, const std::vector<Vec2>& uStar,
                                 const std::vector<Vec2>& interfaceAccel, Real d0, const Vec2& g,
                                 Real dt) {
    const double v0 = double(d0) * double(d0);
    const double gx = double(g.x()) * double(dt), gy = double(g.y()) * double(dt);
    PredictorEnergy e;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (!IsFluidType(p.type[i])) continue;
        const double m = v0 * double(p.rho[i]);
        const double ux = p.u[i].x(), uy = p.u[i].y();
        const double sx = uStar[i].x(), sy = uStar[i].y();
        const double dx = sx - ux, dy = sy - uy;
        const double mx = ux + 0.5 * dx, my = uy + 0.5 * dy;  // (u^n + u*) / 2
        e.dKinetic += m * (mx * dx + my * dy);
        e.gravity += m * (mx * gx + my * gy);
        e.kineticStar += 0.5 * m * (sx * sx + sy * sy);
        if (interfaceAccel.empty()) continue;
        const double bx = sx - double(dt) * interfaceAccel[i].x();
        const double by = sy - double(dt) * interfaceAccel[i].y();
        e.interface += 0.5 * m * ((bx * bx + by * by) - (sx * sx + sy * sy));
    }
    return e;
}

double MeasureProjectionBuoyant(const ParticleArrays& p, const std::vector<Vec2>& uLevelN,
                                const std::vector<Vec2>& uStar, Real d0, const Vec2& g, Real rho0,
                                Real dt) {
    const double v0 = double(d0) * double(d0);
    const double hx = v0 * double(rho0) * double(dt) * double(g.x());
    const double hy = v0 * double(rho0) * double(dt) * double(g.y());
    double w = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (!IsFluidType(p.type[i])) continue;
        const double m = v0 * double(p.rho[i]);
        const double ux = p.u[i].x(), uy = p.u[i].y();
        const double fx = m * (double(uStar[i].x()) - ux) - hx;
        const double fy = m * (double(uStar[i].y()) - uy) - hy;
        w += 0.5 * (fx * (ux + double(uLevelN[i].x())) + fy * (uy + double(uLevelN[i].y())));
    }
    return w;
}

double EnergyReport::BudgetError() const {
    const EnergyCounters& b = budget;
    return (double(b.potential0) - now.potential) - (now.kinetic - double(b.kinetic0)) -
           double(b.viscous) - double(b.ds) - double(b.shifting) - double(b.other) -
           double(b.sediment);
}

double EnergyReport::BuoyantBudgetError() const {
    const EnergyCounters& b = budget;
    return (double(b.buoyant0) - now.buoyant) - (now.kinetic - double(b.kinetic0)) -
           double(b.viscous) - double(b.dsBuoyant) - double(b.shiftingBuoyant) -
           double(b.otherBuoyant) - double(b.sedimentBuoyant);
}

double EnergyReport::BuoyantTimeError() const {
    return BuoyantBudgetError() - double(budget.projectionBuoyant);
}

}  // namespace nigori

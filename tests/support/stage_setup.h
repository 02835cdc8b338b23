#pragma once
/// One stage's surroundings built in code, without a Simulation: settings with the automatic
/// values resolved, kernel, lattice references, the case's particles, domain and lists.
#include "core/geometry.h"
#include "core/lattice.h"
#include "core/neighbours.h"
#include "core/stage_context.h"

namespace nigori::testing {

struct StageSetup {
    SimulationSettings settings;
    WendlandKernel kernel;
    LatticeReference lattice;
    ParticleArrays p;
    DomainBox domain;
    NeighbourGrid grid;

    explicit StageSetup(const SimulationSettings& s) : settings(s) {
        const Real d0 = settings.particles.spacing;
        kernel = WendlandKernel(settings.particles.smoothingRatio * d0);
        lattice = ComputeLatticeReference(kernel, d0);
        ResolveAutomatic(lattice, settings);
        BuildParticles(settings, p);
        domain = ResolveDomain(settings, p, kernel.Support());
        Rebuild();
    }
    /// Lists at p.x within r_e + skin (m) and the number density there.
    void Rebuild(Real skin = 0) {
        BuildNeighbours(p, domain, p.x, kernel.Support() + skin, grid);
        ComputeNumberDensity(kernel, grid, p, p.x, p.n);
    }
    StageContext Context() const {
        return StageContext{settings, kernel, grid, lattice.d0, lattice.detM0};
    }
    /// Index of the fluid particle nearest to x.
    std::size_t FluidNearest(const Vec2& x) const {
        std::size_t best = 0;
        Real bestD = 1e30;
        for (std::size_t i = 0; i < p.Size(); ++i) {
            if (p.Type(i) != ParticleType::Fluid) continue;
            const Real d = (p.x[i] - x).norm();
            if (d < bestD) {
                bestD = d;
                best = i;
            }
        }
        return best;
    }
};

}  // namespace nigori::testing

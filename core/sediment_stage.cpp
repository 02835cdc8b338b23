#include "sediment_stage.h"

#include <limits>

#include "time_step.h"

namespace nigori {

void SedimentStage::SelectModel(SettlingModelKind kind) { settling = MakeSettlingModel(kind); }

void SedimentStage::Initialise(const SimulationSettings& s, const WendlandKernel& k, Real d0,
                               const ParticleArrays& p, const NeighbourGrid& g) {
    factors = ComputeLatticeFactors(k, d0);
    work.owner = DepositOwners(p, g, k.Support());
    for (const FluidBlock& b : s.fluidBlocks)
        if (b.concentration > 0) active = true;
}

void SedimentStage::Restore(const ParticleArrays& p) {
    for (std::size_t i = 0; i < p.Size(); ++i)
        if (p.c[i] > 0 || p.deposit[i] > 0) active = true;
}

void SedimentStage::BeginStep(const ParticleArrays& p) {
    if (!active) {
        for (std::size_t i = 0; i < p.Size() && !active; ++i)
            active = p.c[i] != 0 || p.deposit[i] != 0;
    }
    if (active) uOld = p.u;
}

void SedimentStage::Advance(const StageContext& ctx, ParticleArrays& p, Real dt) {
    AdvanceSediment(ctx, *settling, factors, uOld, dt, p, work);
}

Real SedimentStage::TimeStepLimit(const SimulationSettings& s, const WendlandKernel& k,
                                  Real nutMax) const {
    if (!active) return std::numeric_limits<Real>::infinity();
    return DiffusionTimeStep(s.time, k, nutMax / s.turbulence.sigmaK + s.sediment.diffusivity);
}

}  // namespace nigori

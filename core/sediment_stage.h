#pragma once
/// The sediment stage of the step (isph.md §14 step 12, turbidity.md): whether the state holds
/// sediment, the settling model picked by name, its scratch, the level-n velocities it needs
/// and its time-step limit; the transport itself is AdvanceSediment (sediment.h).
#include <memory>
#include <vector>

#include "sediment.h"
#include "sediment/grain_classes.h"

namespace nigori {

class SedimentStage {
  public:
    /// Pick the settling model (sediment.model).
    void SelectModel(SettlingModelKind kind);
    const SettlingModel& Model() const { return *settling; }

    /// For a fresh particle set on its lists g (radius r_e): lattice factors, the deposit owner
    /// of every dummy, and whether a fluid block carries sediment.
    void Initialise(const SimulationSettings& s, const WendlandKernel& k, Real d0,
                    const ParticleArrays& p, const NeighbourGrid& g);
    /// After a restore: active if any concentration or deposit is positive.
    void Restore(const ParticleArrays& p);

    /// Start of a step: becomes active once any concentration or deposit is set (by the
    /// blocks, a restore or a caller), and then keeps the level-n velocities u^n.
    void BeginStep(const ParticleArrays& p);
    /// Settling, diffusion, deposition, pick-up and mixture density to level n + 1.
    void Advance(const StageContext& ctx, ParticleArrays& p, Real dt);

    /// Whether the state holds sediment (the stage runs).
    bool Active() const { return active; }
    /// s, the diffusion limit with D = nu_t,max / sigma_k + sediment.diffusivity (isph.md §13;
    /// nutMax in m^2/s); +inf when inactive or D <= 0.
    Real TimeStepLimit(const SimulationSettings& s, const WendlandKernel& k, Real nutMax) const;

  private:
    /// hindrance[k][i]: H_k of every fluid particle (sediment.hindered_law) from the classes'
    /// C at the step's start.
    void ClassHindrance(const StageContext& ctx, const std::vector<GrainClass>& classes,
                        const ParticleArrays& p);

    std::unique_ptr<SettlingModel> settling;
    std::vector<std::vector<Real>> hindrance;  ///< 1, per class (several classes only)
    std::vector<Real> totalC, totalDeposit;    ///< 1, m^3/m: sums at the step's start
    SedimentWork work;
    LatticeFactors factors;
    std::vector<Vec2> uOld;  ///< m/s, velocities at level n (Du/Dt for Model-2)
    bool active = false;     ///< any concentration or deposit in the case
};

}  // namespace nigori

#pragma once
/// Turbulence closures behind one narrow interface, picked by name (turbulence.model):
/// "none" or the standard k-epsilon model with log-law wall functions (isph.md §12).
#include <memory>
#include <vector>

#include "stage_context.h"
#include "wall_law.h"  // FrictionVelocity

namespace nigori {

class TurbulenceModel {
  public:
    virtual ~TurbulenceModel() = default;
    virtual const char* Name() const = 0;
    /// Set k and epsilon of a fresh particle set (t = 0).
    virtual void Initialise(const SimulationSettings& s, ParticleArrays& p) const = 0;
    /// At level n (positions and velocities of p): eddy viscosity nu_t^n into p.nut, the
    /// effective wall viscosity of wall-adjacent fluid particles into nuWall (0 where the
    /// wall function does not apply), then advance k and epsilon to level n + 1.
    virtual void Advance(const StageContext& ctx, ParticleArrays& p, Real dt,
                         std::vector<Real>& nuWall) = 0;
    /// m^2/s, the largest eddy viscosity nu_t over the fluid particles from the state (k,
    /// epsilon), so that a restart takes the same step: the model's part of the viscous
    /// time-step limit (isph.md §13). 0 without a turbulence model.
    virtual Real MaxEddyViscosity(const TurbulenceSettings&, const ParticleArrays&) const {
        return 0;
    }
};

std::unique_ptr<TurbulenceModel> MakeTurbulenceModel(TurbulenceModelKind kind);

/// nu_t = C_mu k^2 / epsilon (m^2/s), the standard eddy viscosity.
inline Real EddyViscosity(const TurbulenceSettings& t, Real k, Real eps) {
    return eps > 0 ? t.cMu * k * k / eps : 0;
}

}  // namespace nigori

// Settling model "none": C is a passive scalar of the fluid (diffusion only, no bed exchange).
#include <algorithm>

#include "core/sediment/pair_flux_model.h"

namespace nigori {
namespace {

class NoSettling final : public PairFluxModel<NoSettling> {
  public:
    const char* Name() const override { return "none"; }
    DragLaw DefaultDrag() const override { return DragLaw::Stokes; }
    bool Settles() const override { return false; }
    void Velocities(const StageContext&, ParticleArrays& p, std::vector<Vec2>& us0) const override {
        std::fill(p.us.begin(), p.us.end(), Vec2::Zero());
        us0.assign(p.Size(), Vec2::Zero());
    }
    /// F_ab = 0 (never called: Settles() is false).
    auto MakeFlux(const StageContext&, const ParticleArrays&, const SedimentWork&) const {
        return [](std::size_t, std::size_t) -> Vec2 { return Vec2::Zero(); };
    }
};

}  // namespace

std::unique_ptr<SettlingModel> NewNoSettling() { return std::make_unique<NoSettling>(); }

}  // namespace nigori

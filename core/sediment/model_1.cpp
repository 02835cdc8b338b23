// Settling model "model_1" (paper eq. 3): the constant single-grain settling velocity w along
// g (Stokes, or a drag law) and Kristof's donor branch (turbidity.md §1.1, §1.3).
#include "core/sediment/pair_flux_model.h"

namespace nigori {
namespace {

class Model1 final : public PairFluxModel<Model1> {
  public:
    const char* Name() const override { return "model_1"; }
    DragLaw DefaultDrag() const override { return DragLaw::Stokes; }  // the paper's Stokes law
    void Velocities(const StageContext& ctx, ParticleArrays& p,
                    std::vector<Vec2>& us0) const override {
        const SimulationSettings& s = ctx.settings;
        const Vec2 g = s.fluid.gravity;
        const Real gn = g.norm();
        const Real w = SettlingSpeed(s.sediment.d50, s.sediment.rhoS, s.fluid.rho0, s.fluid.nu, gn,
                                     EffectiveDrag(s.sediment, *this));
        const Vec2 us = gn > 0 ? Vec2(w * g / gn) : Vec2(Vec2::Zero());
        us0.resize(p.Size());
        for (std::size_t i = 0; i < p.Size(); ++i) {
            const bool f = IsFluidType(p.type[i]);
            p.us[i] = f ? us : Vec2(Vec2::Zero());
            us0[i] = p.us[i];
        }
    }
    /// Kristof's branch (eq. 3) with the pair mean u_s: b lies up-settling of a
    /// (u_s . x_ab > 0) -> b donates, F_ab = C_b u_s; else F_ab = C_a u_s.
    auto MakeFlux(const StageContext& ctx, const ParticleArrays& p, const SedimentWork&) const {
        return [&p, per = ctx.grid.Periodic()](std::size_t a, std::size_t b) -> Vec2 {
            const Vec2 xab = per.Separation(p.x[a], p.x[b]);
            const Vec2 ubar = Real(0.5) * (p.us[a] + p.us[b]);
            return ubar.dot(xab) > 0 ? Vec2(p.c[b] * ubar) : Vec2(p.c[a] * ubar);
        };
    }
};

}  // namespace

std::unique_ptr<SettlingModel> NewModel1() { return std::make_unique<Model1>(); }

}  // namespace nigori

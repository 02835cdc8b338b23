// Settling model "model_2": u_s0 = -d^2 (rho_s - rho_l) / (18 mu f(Re_p)) (Du/Dt - g) (paper
// eq. 4) with the filtered acceleration, hindered by (1 - C)^n (eq. 5), and the per-component
// branch of eq. 6 with the Godunov flux of w0 C (1 - C)^n (turbidity.md §1.3 caveat, §3).
#include <cmath>

#include "core/sediment/pair_flux_model.h"

namespace nigori {
namespace {

/// Godunov flux of f = |w| h(C) from the upstream state (Cu, hu) to the downstream (Cd, hd),
/// h(C) = C (1 - C)^n with its maximum hp at Cp = 1/(n+1) (turbidity.md §1.3 caveat).
inline Real GodunovH(Real cu, Real hu, Real cd, Real hd, Real cp, Real hp) {
    if (cu <= cd) return std::min(hu, hd);
    if (cd <= cp && cp <= cu) return hp;
    return std::max(hu, hd);
}

class Model2 final : public PairFluxModel<Model2> {
  public:
    const char* Name() const override { return "model_2"; }
    DragLaw DefaultDrag() const override { return DragLaw::Linear; }  // eq. 4 as written
    bool NeedsFilteredAcceleration() const override { return true; }
    bool Hindered() const override { return true; }
    void Velocities(const StageContext& ctx, ParticleArrays& p,
                    std::vector<Vec2>& us0) const override {
        const SimulationSettings& s = ctx.settings;
        const SedimentSettings& sed = s.sediment;
        const DragLaw law = EffectiveDrag(sed, *this);
        const Vec2 g = s.fluid.gravity;
        us0.resize(p.Size());
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < p.Size(); ++i) {
            if (!IsFluidType(p.type[i])) {
                p.us[i].setZero();
                us0[i].setZero();
                continue;
            }
            const Vec2 drive = p.accel[i] - g;  // Du/Dt - g
            const Real G = drive.norm();
            if (G <= 0) {
                p.us[i].setZero();
                us0[i].setZero();
                continue;
            }
            const Real w = SettlingSpeed(sed.d50, sed.rhoS, s.fluid.rho0, s.fluid.nu, G, law);
            us0[i] = -w / G * drive;
            const Real c = std::clamp(p.c[i], Real(0), Real(1));
            p.us[i] = us0[i] * std::pow(1 - c, sed.hinderedExponent);
        }
    }
    /// w.hind = h(C) = C (1 - C)^n of each particle (C clamped to [0, 1]); for one class of
    /// several, C_k H_k with the stage's hindrance factors.
    void PrepareFlux(const StageContext& ctx, const ParticleArrays& p,
                     SedimentWork& w) const override {
        const Real nh = ctx.settings.sediment.hinderedExponent;
        const std::size_t n = p.Size();
        w.hind.resize(n);
        if (!w.classHind.empty()) {
#pragma omp parallel for schedule(static)
            for (std::size_t i = 0; i < n; ++i)
                w.hind[i] = std::max(p.c[i], Real(0)) * w.classHind[i];
            return;
        }
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < n; ++i) {
            const Real c = std::clamp(p.c[i], Real(0), Real(1));
            w.hind[i] = c * std::pow(1 - c, nh);
        }
    }
    /// Per component k (eq. 6): F_ab,k = u0_k h with the pair mean u0 of the unhindered
    /// velocity and h the Godunov flux of h(C) from the upstream particle along k (or its
    /// plain donor value for sediment.flux = "donor").
    auto MakeFlux(const StageContext& ctx, const ParticleArrays& p, const SedimentWork& w) const {
        const Real nh = ctx.settings.sediment.hinderedExponent;
        const Real cpk = 1 / (nh + 1), hp = cpk * std::pow(1 - cpk, nh);
        // Several classes: the donor value of C_k H_k, upstream along the hindered velocity
        // (a class can move against g in a polydisperse suspension); the Godunov flux is that
        // of one size.
        const bool classes = !w.classHind.empty();
        const bool godunov = ctx.settings.sediment.flux == SettlingFlux::Godunov && !classes;
        return [&p, &w, cpk, hp, godunov, classes, per = ctx.grid.Periodic()](
                   std::size_t a, std::size_t b) -> Vec2 {
            const Vec2 xab = per.Separation(p.x[a], p.x[b]);
            const Vec2 u0 = Real(0.5) * (w.us0[a] + w.us0[b]);
            const Vec2 uh = classes ? Vec2(Real(0.5) * (p.us[a] + p.us[b])) : u0;
            Vec2 f;
            for (int k = 0; k < 2; ++k) {
                const Real uk = u0[k];
                const bool bUp = uh[k] * xab[k] > 0;  // b upstream along component k
                const std::size_t up = bUp ? b : a, dn = bUp ? a : b;
                const Real h = godunov ? GodunovH(p.c[up], w.hind[up], p.c[dn], w.hind[dn], cpk, hp)
                                       : w.hind[up];
                f[k] = uk * h;
            }
            return f;
        };
    }
};

}  // namespace

std::unique_ptr<SettlingModel> NewModel2() { return std::make_unique<Model2>(); }

}  // namespace nigori

#pragma once
/// The flux hook of a settling model: the pair-transfer loop of the sediment stage as a
/// template on the model's pair flux F_ab, and the base class that wires a model's flux
/// functor into SettlingModel's pair hooks. Include it from a model's file only.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "core/sediment/settling_model.h"

namespace nigori {

/// Step 3 of AdvanceSediment (turbidity.md §1.3, §1.4, §6.1): per list entry of each fluid
/// particle i, the volume rate into i (m^2/s per metre) of settling, -2 V0^2 F_ab . grad_a W_ab
/// (normalised) for the canonical pair a < b, blocked into a particle at C >= cMax, plus
/// diffusion, V0^2 K_HL D_ab (C_b - C_a) with the harmonic-mean D; and the limiter's outflow.
/// Against the bed the fluid particle's transfer is the net over its wall and dummy neighbours,
/// -2 V0^2 C_i u_si . sum_b grad_i W_ib (the wall rule C_b = C_i, u_sb = u_si), kept only if it
/// leaves the fluid: a side wall (u_s along it) then takes nothing, a lid gives nothing. It is
/// shared among the bed particles in proportion to their accepting pair terms.
/// pairFlux(a, b) -> Vec2 is F_ab (a < b); it is called once per pair and per side.
template <class Flux>
void SettlingPairTransfers(const StageContext& ctx, const PairTransferSetup& setup,
                           const ParticleArrays& p, SedimentWork& w, const Flux& pairFlux) {
    const SimulationSettings& s = ctx.settings;
    const SedimentSettings& sed = s.sediment;
    const std::size_t n = p.Size();
    const std::uint8_t* type = p.type.data();
    const std::int32_t* list = ctx.grid.Data();
    const WendlandKernel& kern = ctx.kernel;
    const Real re = kern.Support();
    const Real v0 = ctx.d0 * ctx.d0;
    const auto& x = p.x;
    const bool settling = setup.settling;
    const Real dNorm = setup.dNorm;
    const Real sigmaK = s.turbulence.sigmaK;
    const Real cMax = sed.cMax;
    // Saturation is of the total C (all classes).
    const Real* cSat = w.cTotal != nullptr ? w.cTotal->data() : p.c.data();
    // D_i = nu_t / sigma_k + background (m^2/s).
    auto diff = [&](std::size_t i) { return p.nut[i] / sigmaK + sed.diffusivity; };

    w.pairT.resize(ctx.grid.TotalPairs());
    w.outflow.assign(n, 0);
    w.wallT.assign(n, 0);
    w.wallPos.assign(n, 0);
    const Real pairCoef = setup.pairCoef;
    // Into a (a < b) across the fluid pair (a, b) at distance r < r_e.
    const auto intoA = [&](std::size_t a, std::size_t b, Real r) {
        Real ta = 0;
        if (settling) {
            const Vec2 gradA = kern.dWOverR(r) * ctx.Sep(x[a], x[b]);
            ta = pairCoef * pairFlux(a, b).dot(gradA);
            // Acceptance blocked at saturation.
            if ((ta > 0 && cSat[a] >= cMax) || (ta < 0 && cSat[b] >= cMax)) ta = 0;
        }
        const Real da = diff(a), db = diff(b);
        if (da + db > 0) {
            const Real dab = 2 * da * db / (da + db);
            ta += v0 * dNorm * Real(0.5) * v0 * kern.Khl(r) * dab * (p.c[b] - p.c[a]);
        }
        return ta;
    };
    // Pass 1: each fluid pair once, from its lower index, into both list entries (the other
    // entry found in the higher one's list; the lists are symmetric). A pair's transfer is
    // the same bits from either side, so this is the per-side loop's result at half the cost.
    std::fill(w.pairT.begin(), w.pairT.end(), std::numeric_limits<Real>::quiet_NaN());
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(type[i])) continue;
        for (auto q = ctx.grid.Begin(i); q < ctx.grid.End(i); ++q) {
            const auto j = static_cast<std::size_t>(list[q]);
            if (!IsFluidType(type[j])) {
                w.pairT[static_cast<std::size_t>(q)] = 0;
                continue;
            }
            if (j < i) continue;  // written from j
            const Real r = ctx.Sep(x[j], x[i]).norm();
            const Real ta = r < re ? intoA(i, j, r) : Real(0);
            w.pairT[static_cast<std::size_t>(q)] = ta;
            auto m = ctx.grid.Begin(j);
            while (m < ctx.grid.End(j) && static_cast<std::size_t>(list[m]) != i) ++m;
            if (m < ctx.grid.End(j)) w.pairT[static_cast<std::size_t>(m)] = -ta;
        }
    }
    // Pass 2: per particle, in list order, the limiter's outflow and the bed terms.
#pragma omp parallel for schedule(dynamic, 64)
    for (std::size_t i = 0; i < n; ++i) {
        if (!IsFluidType(type[i])) continue;
        Real out = 0, pos = 0;
        Vec2 gsum = Vec2::Zero();
        const Vec2 fi = p.c[i] * p.us[i];
        for (auto q = ctx.grid.Begin(i); q < ctx.grid.End(i); ++q) {
            const auto j = static_cast<std::size_t>(list[q]);
            Real& t = w.pairT[static_cast<std::size_t>(q)];
            if (IsFluidType(type[j]) && j < i && std::isnan(t)) {
                // Not written from j (NaN: j's list without i, not met, kept for safety).
                const Real r = ctx.Sep(x[j], x[i]).norm();
                t = r < re ? -intoA(j, i, r) : Real(0);
            }
            if (settling && (IsWallType(type[j]) || IsDummyType(type[j]))) {
                const Real r = ctx.Sep(x[j], x[i]).norm();
                if (r < re) {
                    const Vec2 gradI = kern.dWOverR(r) * ctx.Sep(x[i], x[j]);
                    gsum += gradI;
                    pos += std::max(Real(0), -pairCoef * fi.dot(gradI));
                }
            }
            if (t < 0) out -= t;
        }
        const Real tw = std::min(Real(0), pairCoef * fi.dot(gsum));
        w.wallT[i] = pos > 0 ? tw : Real(0);
        w.wallPos[i] = pos;
        w.outflow[i] = out - w.wallT[i];
    }
}

/// Base of a settling model with the flux functor Derived::MakeFlux(ctx, p, w): a callable
/// (a, b) -> Vec2 returning F_ab for a < b, built once per step (after PrepareFlux).
/// PairTransfers runs SettlingPairTransfers with it inlined; PairFlux calls it once.
template <class Derived>
class PairFluxModel : public SettlingModel {
  public:
    void PrepareFlux(const StageContext&, const ParticleArrays&, SedimentWork&) const override {}
    Vec2 PairFlux(const StageContext& ctx, const ParticleArrays& p, const SedimentWork& w,
                  std::size_t a, std::size_t b) const final {
        return Self().MakeFlux(ctx, p, w)(a, b);
    }
    void PairTransfers(const StageContext& ctx, const PairTransferSetup& setup,
                       const ParticleArrays& p, SedimentWork& w) const final {
        SettlingPairTransfers(ctx, setup, p, w, Self().MakeFlux(ctx, p, w));
    }

  private:
    const Derived& Self() const { return static_cast<const Derived&>(*this); }
};

}  // namespace nigori

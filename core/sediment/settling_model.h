#pragma once
/// Settling models (turbidity.md §1, §3): the interface each model implements in its own file
/// (none.cpp, model_1.cpp, model_2.cpp), the registry that names them (sediment.model), and the
/// single-grain settling speed they share.
///
/// Adding a model: a file core/sediment/<name>.cpp with a class deriving from
/// PairFluxModel<Class> (pair_flux_model.h: Name, DefaultDrag, Velocities, MakeFlux; optionally
/// PrepareFlux, NeedsFilteredAcceleration, Settles) and its factory New<Class>(); the factory's
/// declaration and one line in kSettlingModels (settling_model.cpp); a SettlingModelKind value
/// (core/settings.h, which the settings and checkpoints store).
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/sediment/work.h"
#include "core/stage_context.h"

namespace nigori {

/// Single-grain settling speed w (m/s) under a driving acceleration of magnitude G (m/s^2):
/// w f(Re_p) = d^2 (rho_s - rho_l) G / (18 rho_l nu), Re_p = w d / nu (turbidity.md §3.2;
/// G = |Du/Dt - g|, = g at rest). law must not be Auto.
Real SettlingSpeed(Real d50, Real rhoS, Real rhoL, Real nu, Real G, DragLaw law);

/// Model-independent constants of the pair-transfer loop (set by AdvanceSediment).
struct PairTransferSetup {
    bool settling = true;  ///< SettlingModel::Settles(): settling flux and bed exchange on
    Real pairCoef = 0;     ///< m^4, -2 V0^2 / (lattice value of the settling operator)
    Real dNorm = 1;        ///< 1, 4 / (lattice value of the HL Laplacian of r^2)
};

/// A settling model: the settling velocity of every fluid particle and the pair flux vector
/// F_ab of -div(u_s C) ~ -2 sum_j V_j F_ij . grad_i W_ij (turbidity.md §1.3), with what they
/// need (drag law, filtered acceleration). AdvanceSediment (transport.cpp) asks only this
/// interface; a model derives from PairFluxModel (pair_flux_model.h), which implements the
/// pair hooks from the model's flux functor.
class SettlingModel {
  public:
    virtual ~SettlingModel() = default;
    /// The registry name (sediment.model).
    virtual const char* Name() const = 0;
    /// The drag law when sediment.drag = "auto".
    virtual DragLaw DefaultDrag() const = 0;
    /// Whether Velocities reads the filtered fluid acceleration p.accel (AdvanceSediment
    /// then updates the filter first, turbidity.md §3.2).
    virtual bool NeedsFilteredAcceleration() const { return false; }
    /// Whether the grains move relative to the fluid (false: no settling flux and no bed
    /// exchange; C only diffuses).
    virtual bool Settles() const { return true; }
    /// Whether the settling is hindered by the concentration (Model-2). With grain-size
    /// classes the stage then sets w.classHind from sediment.hindered_law, p.us becomes
    /// u_s0 H_k, and PrepareFlux uses C_k H_k.
    virtual bool Hindered() const { return false; }
    /// u_s (m/s) of each fluid particle into p.us (and the unhindered u_s0 into us0); 0 on
    /// the others.
    virtual void Velocities(const StageContext& ctx, ParticleArrays& p,
                            std::vector<Vec2>& us0) const = 0;
    /// After Velocities: the per-step state of the pair flux (Model-2: w.hind).
    virtual void PrepareFlux(const StageContext& ctx, const ParticleArrays& p,
                             SedimentWork& w) const = 0;
    /// F_ab (m/s, C u_s of the pair) for a < b, after PrepareFlux. The transfer into a is
    /// pairCoef F_ab . grad_a W_ab and b gets its negative, so any F_ab conserves volume.
    /// One virtual call per pair: for tests and diagnostics (PairTransfers inlines it).
    virtual Vec2 PairFlux(const StageContext& ctx, const ParticleArrays& p, const SedimentWork& w,
                          std::size_t a, std::size_t b) const = 0;
    /// Step 3 of AdvanceSediment: settling and diffusion pair transfers into w.pairT, the
    /// limiter's w.outflow and the bed terms w.wallT, w.wallPos (SettlingPairTransfers with
    /// this model's flux inlined).
    virtual void PairTransfers(const StageContext& ctx, const PairTransferSetup& setup,
                               const ParticleArrays& p, SedimentWork& w) const = 0;
};

/// The drag law a model uses: s.drag, or the model's DefaultDrag() when it is "auto"
/// (stokes for Model-1, the paper's Stokes law; linear for Model-2, the paper's eq. 4).
DragLaw EffectiveDrag(const SedimentSettings& s, const SettlingModel& model);
DragLaw EffectiveDrag(const SedimentSettings& s, SettlingModelKind model);

/// One registered settling model (settling_model.cpp holds the table, one line each).
struct SettlingModelEntry {
    SettlingModelKind kind;
    const char* name;         ///< the sediment.model value, = SettlingModel::Name()
    const char* description;  ///< a phrase for the case key documentation: "name (description)"
    std::unique_ptr<SettlingModel> (*make)();
};

/// The registered models in registry order ("none" first).
std::span<const SettlingModelEntry> SettlingModelRegistry();
/// Their names, in registry order (the allowed values of sediment.model).
std::vector<std::string> SettlingModelNames();
/// The entry named name, or nullptr.
const SettlingModelEntry* FindSettlingModel(std::string_view name);
/// The entry of kind ("none" for a kind not registered).
const SettlingModelEntry& SettlingModelInfo(SettlingModelKind kind);

std::unique_ptr<SettlingModel> MakeSettlingModel(SettlingModelKind kind);
const char* SettlingModelName(SettlingModelKind kind);

}  // namespace nigori

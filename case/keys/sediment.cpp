/// [sediment] and [sediment.pickup]: the grains, the settling model and the pick-up of
/// deposited sediment.
#include "core/sediment.h"

#include "case/keys/builders.h"
#include "case/keys/tables.h"

namespace nigori::casekeys {

namespace {

/// The values of sediment.model: the settling-model registry (core/sediment/settling_model.h),
/// in its order (the first is written back for an unknown kind).
Options<SettlingModelKind> SettlingModelChoices() {
    Options<SettlingModelKind> choices;
    for (const SettlingModelEntry& e : SettlingModelRegistry()) choices.push_back({e.name, e.kind});
    return choices;
}

/// "settling model: a (..), b (..) or c (..)" from the registry's descriptions.
std::string SettlingModelDescription() {
    const auto models = SettlingModelRegistry();
    std::string text = "settling model: ";
    for (std::size_t k = 0; k < models.size(); ++k) {
        if (k > 0) text += k + 1 == models.size() ? " or " : ", ";
        text += std::string(models[k].name) + " (" + models[k].description + ")";
    }
    return text;
}

/// model, d50, rho_s, hindered_exponent, drag, flux: the grains and how they settle.
void AddSettlingKeys(std::vector<KeyDef>& keys) {
    keys.push_back(Choice<SettlingModelKind>("sediment.model", SettlingModelDescription(),
                                             SettlingModelChoices(),
                                             NIGORI_FIELD(c.sim.sediment.model)));
    keys.push_back(Number("sediment.d50", "m", GreaterThan(0), "grain diameter d50",
                          NIGORI_FIELD(c.sim.sediment.d50)));
    KeyDef rhoS = Number("sediment.rho_s", "kg/m^3", GreaterThan(0), "grain density rho_s",
                         NIGORI_FIELD(c.sim.sediment.rhoS));
    rhoS.describesState = true;  // the particles' mixture densities were made with it
    keys.push_back(rhoS);
    keys.push_back(Number("sediment.hindered_exponent", "", AtLeast(0),
                          "n of the hindered settling (1 - C)^n (Richardson & Zaki), model_2",
                          NIGORI_FIELD(c.sim.sediment.hinderedExponent)));
    keys.push_back(Choice<DragLaw>(
        "sediment.drag",
        "drag law of the grain settling speed: stokes (f = 1), linear (f = 1 + 0.15 Re_p, the "
        "paper's eq. 4), schiller_naumann (f = 1 + 0.15 Re_p^0.687) or auto (stokes for "
        "model_1, linear for model_2)",
        {{"auto", DragLaw::Auto},
         {"stokes", DragLaw::Stokes},
         {"linear", DragLaw::Linear},
         {"schiller_naumann", DragLaw::SchillerNaumann}},
        NIGORI_FIELD(c.sim.sediment.drag)));
    keys.push_back(Choice<SettlingFlux>(
        "sediment.flux",
        "model_2 pair flux per component: godunov (exact Riemann flux of w0 C (1 - C)^n; donor "
        "below the flux maximum) or donor (upwind value everywhere)",
        {{"godunov", SettlingFlux::Godunov}, {"donor", SettlingFlux::Donor}},
        NIGORI_FIELD(c.sim.sediment.flux)));
}

/// c_max .. accel_clip: the operators' limits, diffusion and the model_2 acceleration.
void AddOperatorKeys(std::vector<KeyDef>& keys) {
    keys.push_back(Number("sediment.c_max", "", Interval(0, false, 1, true),
                          "a particle at C >= c_max accepts no more settling sediment",
                          NIGORI_FIELD(c.sim.sediment.cMax)));
    keys.push_back(Number("sediment.diffusivity", "m^2/s", AtLeast(0),
                          "background diffusivity added to nu_t / sigma_k",
                          NIGORI_FIELD(c.sim.sediment.diffusivity)));
    keys.push_back(Flag("sediment.lattice_normalisation",
                        "divide the settling and diffusion operators by their value on the "
                        "initial lattice (exact there; conservative)",
                        NIGORI_FIELD(c.sim.sediment.latticeNormalisation)));
    keys.push_back(Number("sediment.accel_filter_time", "s", AtLeast(0),
                          "time constant of the exponential filter of Du/Dt (model_2); 0: off",
                          NIGORI_FIELD(c.sim.sediment.accelFilterTime)));
    keys.push_back(Flag("sediment.accel_shepard",
                        "Shepard-average Du/Dt over fluid neighbours (model_2)",
                        NIGORI_FIELD(c.sim.sediment.accelShepard)));
    keys.push_back(Number("sediment.accel_clip", "", AtLeast(0),
                          "clip |Du/Dt| to accel_clip * |g| (model_2)",
                          NIGORI_FIELD(c.sim.sediment.accelClip)));
}

/// [sediment.pickup]: pick-up from the bed and the bed shear it needs.
void AddPickupKeys(std::vector<KeyDef>& keys) {
    keys.push_back(Flag("sediment.pickup.enabled",
                        "pick-up of deposited sediment (Nielsen 1992 / van Rijn 1984, paper eq. 7)",
                        NIGORI_FIELD(c.sim.sediment.pickup.enabled)));
    keys.push_back(Number("sediment.pickup.tau_c", "", GreaterThan(0),
                          "critical Shields number tau*_c",
                          NIGORI_FIELD(c.sim.sediment.pickup.tauC)));
    keys.push_back(Number("sediment.pickup.cp", "", AtLeast(0), "pick-up constant C_p",
                          NIGORI_FIELD(c.sim.sediment.pickup.cp)));
    keys.push_back(Choice<ShieldsMethod>(
        "sediment.pickup.shields",
        "bed shear from the near-wall flow: log_smooth (smooth log law, viscous below y+ = 11), "
        "log_rough (k_s = roughness * d50), viscous (u*^2 = nu u_t / y) or fixed (shields_fixed)",
        {{"log_smooth", ShieldsMethod::LogSmooth},
         {"log_rough", ShieldsMethod::LogRough},
         {"viscous", ShieldsMethod::Viscous},
         {"fixed", ShieldsMethod::Fixed}},
        NIGORI_FIELD(c.sim.sediment.pickup.shields)));
    keys.push_back(Number("sediment.pickup.shields_fixed", "", AtLeast(0),
                          "prescribed Shields number for shields = \"fixed\"",
                          NIGORI_FIELD(c.sim.sediment.pickup.shieldsFixed)));
    keys.push_back(Number("sediment.pickup.kappa", "", GreaterThan(0),
                          "von Karman constant of the bed shear laws",
                          NIGORI_FIELD(c.sim.sediment.pickup.kappa)));
    keys.push_back(Number("sediment.pickup.log_e", "", GreaterThan(1),
                          "smooth-wall constant E of log_smooth",
                          NIGORI_FIELD(c.sim.sediment.pickup.logE)));
    keys.push_back(Number("sediment.pickup.roughness", "", GreaterThan(0), "k_s / d50 of log_rough",
                          NIGORI_FIELD(c.sim.sediment.pickup.roughness)));
}

}  // namespace

void AddSedimentKeys(std::vector<KeyDef>& keys) {
    AddSettlingKeys(keys);
    AddOperatorKeys(keys);
    AddPickupKeys(keys);
}

}  // namespace nigori::casekeys

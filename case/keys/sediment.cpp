/// [sediment] and [sediment.pickup]: the grains, the settling model and the pick-up of
/// deposited sediment.
#include "core/sediment.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "case/keys/builders.h"
#include "case/keys/tables.h"
#include "core/sediment/grain_classes.h"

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
    KeyDef d50 = Number("sediment.d50", "m", GreaterThan(0),
                        "grain diameter d50 (one grain size; with [[sediment.class]] blocks it is "
                        "theirs: one class's d, or the mass median of several, and may not be "
                        "given; with sediment.distribution the distribution's median)",
                        NIGORI_FIELD(c.sim.sediment.d50));
    d50.get = [](const Case& c, std::size_t) -> std::optional<KeyValue> {
        if (!c.sim.sediment.classes.empty()) return std::nullopt;
        return Some<Real>(c.sim.sediment.d50);
    };
    d50.unsetNote = "set by the grain-size classes";
    keys.push_back(d50);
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

/// hindered_law and distribution: several grain sizes (issue 16).
void AddClassKeys(std::vector<KeyDef>& keys) {
    keys.push_back(Choice<HinderedLaw>(
        "sediment.hindered_law",
        "hindered settling of several grain-size classes (model_2): mlb (Masliyah 1979 / "
        "Lockett & Bassoon 1979: slip from the total C and the mixture density) or "
        "richardson_zaki ((1 - C)^n of the total C for each class); one class: (1 - C)^n",
        {{"mlb", HinderedLaw::Mlb}, {"richardson_zaki", HinderedLaw::RichardsonZaki}},
        NIGORI_FIELD(c.sim.sediment.hinderedLaw)));
    KeyDef kind = Choice<bool>(
        "sediment.distribution.kind",
        "grain-size distribution made into [[sediment.class]] blocks of equal mass: none or "
        "lognormal (d50, sigma_g, classes)",
        {{"none", false}, {"lognormal", true}}, NIGORI_FIELD(c.sim.sediment.distribution.enabled));
    kind.describesState = true;
    keys.push_back(kind);
    KeyDef d50 = Number("sediment.distribution.d50", "m", GreaterThan(0),
                        "median grain diameter of the log-normal distribution",
                        NIGORI_FIELD(c.sim.sediment.distribution.d50));
    d50.describesState = true;
    d50.defaultText = "sediment.d50";
    keys.push_back(d50);
    KeyDef sigma = Number("sediment.distribution.sigma_g", "", AtLeast(1),
                          "geometric standard deviation sigma_g = sqrt(d84 / d16)",
                          NIGORI_FIELD(c.sim.sediment.distribution.sigmaG));
    sigma.describesState = true;
    keys.push_back(sigma);
    KeyDef n = Integer("sediment.distribution.classes", Interval(2, true, 64, true),
                       "number of classes of equal mass (named c1 .. cN, fine to coarse)",
                       NIGORI_FIELD(c.sim.sediment.distribution.classes));
    n.describesState = true;
    keys.push_back(n);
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
    AddClassKeys(keys);
    AddOperatorKeys(keys);
    AddPickupKeys(keys);
}

void AddSedimentClassBlockKeys(std::vector<KeyDef>& keys) {
    KeyDef name = Text("sediment.class[].name",
                       "label of the class in outputs (concentration_<name>, "
                       "suspended_volume_<name>, mass_per_area_<name>, ...)",
                       NIGORI_FIELD(c.sim.sediment.classes[i].name));
    name.defaultText = "\"class<index>\" (index from 0)";
    name.allowedText = "letters, digits and _; unique";
    name.check = [](const Case&, std::size_t, const KeyValue& v) -> std::string {
        const auto& s = std::get<std::string>(v);
        if (s.empty()) return "must not be empty";
        for (const char ch : s) {
            const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                            (ch >= '0' && ch <= '9') || ch == '_';
            if (!ok) return fmt::format("\"{}\" may contain only letters, digits and _", s);
        }
        return "";
    };
    keys.push_back(name);
    KeyDef d = Number("sediment.class[].d", "m", GreaterThan(0), "grain diameter of the class",
                      NIGORI_FIELD(c.sim.sediment.classes[i].d));
    d.required = true;
    d.defaultText = "required";
    keys.push_back(d);
    KeyDef fraction = Number("sediment.class[].fraction", "", Interval(0, false, 1, true),
                             "share of the class in the sediment volume of every turbid block "
                             "(the fractions sum to 1)",
                             NIGORI_FIELD(c.sim.sediment.classes[i].fraction));
    fraction.required = true;
    fraction.defaultText = "required";
    keys.push_back(fraction);
    KeyDef rho = Number("sediment.class[].rho_s", "kg/m^3", GreaterThan(0),
                        "grain density of the class", NIGORI_FIELD(c.sim.sediment.classes[i].rhoS));
    rho.defaultText = "sediment.rho_s";
    rho.get = [](const Case& c, std::size_t i) -> std::optional<KeyValue> {
        const Real r = c.sim.sediment.classes[i].rhoS;
        if (r <= 0) return std::nullopt;
        return Some<Real>(r);
    };
    rho.unsetNote = "sediment.rho_s";
    keys.push_back(rho);
}

BlockDef SedimentClassBlockDef() {
    BlockDef b;
    b.table = "sediment.class";
    b.count = [](const Case& c) { return c.sim.sediment.classes.size() - c.generated.classes; };
    b.append = [](Case& c) { c.sim.sediment.classes.emplace_back(); };
    b.finish = [](Case& c, std::size_t i, const KeyContext& ctx) {
        if (!ctx.Given(ValuePath("sediment.class", true, i, "name")))
            c.sim.sediment.classes[i].name = fmt::format("class{}", i);
    };
    return b;
}

void FinishSediment(Case& c, const KeyContext& ctx) {
    SedimentSettings& sed = c.sim.sediment;
    if (sed.distribution.enabled) {
        if (!sed.classes.empty())
            ctx.Fail("sediment.distribution.kind",
                     "sediment.distribution and [[sediment.class]] blocks are both given: the "
                     "distribution makes the classes, so give one or the other");
        // The distribution's median is sediment.d50 unless it is given (then they agree).
        const bool both = ctx.Given("sediment.d50") && ctx.Given("sediment.distribution.d50");
        if (both && sed.d50 != sed.distribution.d50)
            ctx.Fail("sediment.distribution.d50",
                     fmt::format("differs from sediment.d50 ({} m); give one of them",
                                 FormatReal(sed.d50)));
        if (!ctx.Given("sediment.distribution.d50")) sed.distribution.d50 = sed.d50;
        sed.classes = LognormalClasses(sed.distribution.d50, sed.distribution.sigmaG,
                                       sed.distribution.classes);
        c.generated.classes = sed.classes.size();
    }
    if (sed.classes.empty()) return;
    if (!sed.distribution.enabled && ctx.Given("sediment.d50"))
        ctx.Fail("sediment.d50",
                 "is set by the grain-size classes (one class's d, or the mass median of "
                 "several); give each class's d instead");
    Real sum = 0;
    for (std::size_t i = 0; i < sed.classes.size(); ++i) {
        sum += sed.classes[i].fraction;
        for (std::size_t k = 0; k < i; ++k) {
            if (sed.classes[i].name == sed.classes[k].name)
                ctx.Fail(ValuePath("sediment.class", true, i, "name"),
                         fmt::format("class name \"{}\" is already used by sediment.class[{}]; "
                                     "class names must be unique",
                                     sed.classes[i].name, k));
        }
    }
    if (std::abs(sum - 1) > 1e-9)
        ctx.Fail(ValuePath("sediment.class", true, 0, "fraction"),
                 fmt::format("the fractions of the {} classes sum to {}, not 1 (within 1e-9)",
                             sed.classes.size(), FormatReal(sum)));
    if (sed.classes.size() == 1) {
        // One class is one grain size: the run before classes existed, bit for bit.
        sed.d50 = sed.classes[0].d;
        if (sed.classes[0].rhoS > 0) sed.rhoS = sed.classes[0].rhoS;
        return;
    }
    // Several: d50 is the mass median of the fractions.
    std::vector<Real> d, m;
    for (const SedimentClass& k : sed.classes) {
        d.push_back(k.d);
        m.push_back(k.fraction);
    }
    sed.d50 = MassMedianDiameter(d, m);
}

}  // namespace nigori::casekeys

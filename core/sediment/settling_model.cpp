// The registry of settling models and the single-grain settling speed (turbidity.md §3.2).
#include "core/sediment/settling_model.h"

#include <cmath>

namespace nigori {

Real SettlingSpeed(Real d50, Real rhoS, Real rhoL, Real nu, Real G, DragLaw law) {
    const Real stokes = d50 * d50 * (rhoS - rhoL) * G / (18 * rhoL * nu);
    if (stokes <= 0 || law == DragLaw::Stokes || law == DragLaw::Auto) return stokes;
    const Real a = Real(0.15) * d50 / nu;  // Re_p = w d / nu = (a / 0.15) w
    if (law == DragLaw::Linear) {
        // w (1 + a w) = w_St: the positive root, in the cancellation-free form.
        return 2 * stokes / (1 + std::sqrt(1 + 4 * a * stokes));
    }
    // Schiller-Naumann: Newton on g(w) = w (1 + 0.15 Re^0.687) - w_St from the linear root.
    Real w = 2 * stokes / (1 + std::sqrt(1 + 4 * a * stokes));
    for (int it = 0; it < 20; ++it) {
        const Real re = w * d50 / nu;
        const Real p = std::pow(re, Real(0.687));
        const Real g = w * (1 + Real(0.15) * p) - stokes;
        const Real dg = 1 + Real(0.15) * Real(1.687) * p;
        const Real step = g / dg;
        w -= step;
        if (std::abs(step) <= Real(1e-14) * w) break;
    }
    return w;
}

DragLaw EffectiveDrag(const SedimentSettings& s, const SettlingModel& model) {
    return s.drag != DragLaw::Auto ? s.drag : model.DefaultDrag();
}

DragLaw EffectiveDrag(const SedimentSettings& s, SettlingModelKind model) {
    if (s.drag != DragLaw::Auto) return s.drag;
    return MakeSettlingModel(model)->DefaultDrag();
}

// The models, one file each (core/sediment/<name>.cpp).
std::unique_ptr<SettlingModel> NewNoSettling();
std::unique_ptr<SettlingModel> NewModel1();
std::unique_ptr<SettlingModel> NewModel2();

namespace {

/// Every settling model, once: {kind, name, description, factory}. "none" first (the default).
constexpr SettlingModelEntry kSettlingModels[] = {
    {SettlingModelKind::None, "none", "C is a passive density scalar", &NewNoSettling},
    {SettlingModelKind::Model1, "model_1",
     "constant Stokes velocity, Kristof's donor branch, paper eq. 3", &NewModel1},
    {SettlingModelKind::Model2, "model_2",
     "velocity from the fluid acceleration, hindered settling, paper eqs. 4-6", &NewModel2},
};

}  // namespace

std::span<const SettlingModelEntry> SettlingModelRegistry() { return kSettlingModels; }

std::vector<std::string> SettlingModelNames() {
    std::vector<std::string> names;
    for (const SettlingModelEntry& e : kSettlingModels) names.emplace_back(e.name);
    return names;
}

const SettlingModelEntry* FindSettlingModel(std::string_view name) {
    for (const SettlingModelEntry& e : kSettlingModels)
        if (name == e.name) return &e;
    return nullptr;
}

const SettlingModelEntry& SettlingModelInfo(SettlingModelKind kind) {
    for (const SettlingModelEntry& e : kSettlingModels)
        if (e.kind == kind) return e;
    return kSettlingModels[0];
}

std::unique_ptr<SettlingModel> MakeSettlingModel(SettlingModelKind kind) {
    return SettlingModelInfo(kind).make();
}

const char* SettlingModelName(SettlingModelKind kind) { return SettlingModelInfo(kind).name; }

}  // namespace nigori

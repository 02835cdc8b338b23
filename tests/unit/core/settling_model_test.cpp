// Settling models behind their interface (turbidity.md §1.3, §3): the registry, each model's
// velocity and pair flux, the flux hook's conservation, a model defined here taking its own
// flux path through AdvanceSediment, and the shared wall law (turbidity.md §2.4).
#include <gtest/gtest.h>

#include <algorithm>
#include <cfenv>
#include <cmath>
#include <random>
#include <set>
#include <string>

#include "core/neighbour_grid.h"
#include "core/sediment.h"
#include "core/sediment/pair_flux_model.h"
#include "core/wall_law.h"

namespace nigori {
namespace {

constexpr Real kG = 9.81;

TEST(SettlingRegistry, ListsExactlyTheModelsAndRoundTripsNames) {
    const std::vector<std::string> names = SettlingModelNames();
    EXPECT_EQ(names, (std::vector<std::string>{"none", "model_1", "model_2"}));
    std::set<SettlingModelKind> kinds;
    for (const SettlingModelEntry& e : SettlingModelRegistry()) {
        kinds.insert(e.kind);
        ASSERT_NE(FindSettlingModel(e.name), nullptr) << e.name;
        EXPECT_EQ(FindSettlingModel(e.name)->kind, e.kind);
        EXPECT_STREQ(SettlingModelName(e.kind), e.name);
        EXPECT_STREQ(SettlingModelInfo(e.kind).name, e.name);
        EXPECT_STREQ(MakeSettlingModel(e.kind)->Name(), e.name);
        EXPECT_GT(std::string(e.description).size(), 10u) << e.name;
    }
    EXPECT_EQ(kinds.size(), names.size());  // each kind once
    EXPECT_EQ(FindSettlingModel("model_3"), nullptr);
    EXPECT_EQ(FindSettlingModel(""), nullptr);
}

TEST(SettlingRegistry, ModelPropertiesAndDefaultDrag) {
    SedimentSettings sed;
    sed.drag = DragLaw::Auto;
    EXPECT_EQ(EffectiveDrag(sed, SettlingModelKind::None), DragLaw::Stokes);
    EXPECT_EQ(EffectiveDrag(sed, SettlingModelKind::Model1), DragLaw::Stokes);
    EXPECT_EQ(EffectiveDrag(sed, SettlingModelKind::Model2), DragLaw::Linear);
    EXPECT_EQ(EffectiveDrag(sed, *MakeSettlingModel(SettlingModelKind::Model2)), DragLaw::Linear);
    sed.drag = DragLaw::SchillerNaumann;
    for (const SettlingModelEntry& e : SettlingModelRegistry())
        EXPECT_EQ(EffectiveDrag(sed, e.kind), DragLaw::SchillerNaumann) << e.name;
    EXPECT_FALSE(MakeSettlingModel(SettlingModelKind::None)->Settles());
    EXPECT_TRUE(MakeSettlingModel(SettlingModelKind::Model1)->Settles());
    EXPECT_TRUE(MakeSettlingModel(SettlingModelKind::Model2)->Settles());
    EXPECT_FALSE(MakeSettlingModel(SettlingModelKind::None)->NeedsFilteredAcceleration());
    EXPECT_FALSE(MakeSettlingModel(SettlingModelKind::Model1)->NeedsFilteredAcceleration());
    EXPECT_TRUE(MakeSettlingModel(SettlingModelKind::Model2)->NeedsFilteredAcceleration());
}

/// A small set of fluid particles (random positions within one kernel support, random C in
/// [cLo, cHi]) and one wall particle, binned for the kernel.
struct Set {
    SimulationSettings s;
    ParticleArrays p;
    WendlandKernel k{0.012};
    NeighbourGrid grid;
    Real d0 = 0.01;
    StageContext Ctx() const { return StageContext{s, k, grid, d0, 1}; }

    Set(SettlingModelKind model, int n, Real cLo, Real cHi, unsigned seed = 3,
        const Vec2& wall = Vec2(0, -0.02)) {
        s.particles.spacing = d0;
        s.sediment.model = model;
        s.sediment.drag = DragLaw::Stokes;
        std::mt19937 rng(seed);
        std::uniform_real_distribution<Real> pos(-0.015, 0.015), conc(cLo, cHi);
        for (int i = 0; i < n; ++i) {
            p.Add(Vec2(pos(rng), pos(rng)), ParticleType::Fluid, 1000, 0);
            p.c.back() = conc(rng);
        }
        p.Add(wall, ParticleType::Wall, 1000, 1);
        std::vector<std::uint8_t> all(p.Size(), 1);
        grid.Bin(p.x, all, Vec2(-1, -1), Vec2(1, 1), k.Support());
        grid.BuildLists(p.x, all, k.Support());
    }
};

// Model-1: every fluid particle settles at the Stokes speed w along g (paper eq. 3), walls not.
TEST(SettlingModels, Model1VelocityIsStokesAlongGravity) {
    Set set(SettlingModelKind::Model1, 6, 0, 0.3);
    set.s.fluid.gravity = Vec2(-kG * std::sin(0.3), -kG * std::cos(0.3));
    const SedimentSettings& sed = set.s.sediment;
    const Real w =
        SettlingSpeed(sed.d50, sed.rhoS, set.s.fluid.rho0, set.s.fluid.nu, kG, DragLaw::Stokes);
    EXPECT_NEAR(w, sed.d50 * sed.d50 * (sed.rhoS - 1000) * kG / (18 * 1000 * set.s.fluid.nu),
                1e-15);
    std::vector<Vec2> us0;
    MakeSettlingModel(SettlingModelKind::Model1)->Velocities(set.Ctx(), set.p, us0);
    for (std::size_t i = 0; i + 1 < set.p.Size(); ++i) {
        EXPECT_NEAR((set.p.us[i] - w * set.s.fluid.gravity / kG).norm(), 0, 1e-15 * w) << i;
        EXPECT_EQ(us0[i], set.p.us[i]);
    }
    EXPECT_EQ(set.p.us.back(), Vec2::Zero());
}

// Model-2 at rest with Stokes drag: u_s0 = Model-1's velocity, u_s = u_s0 (1 - C)^n (eq. 5).
TEST(SettlingModels, Model2AtRestIsHinderedModel1) {
    Set set(SettlingModelKind::Model2, 6, 0, 0.3);
    ParticleArrays p1 = set.p;
    std::vector<Vec2> us0, us01;
    MakeSettlingModel(SettlingModelKind::Model2)->Velocities(set.Ctx(), set.p, us0);
    MakeSettlingModel(SettlingModelKind::Model1)->Velocities(set.Ctx(), p1, us01);
    const Real n = set.s.sediment.hinderedExponent;
    for (std::size_t i = 0; i + 1 < set.p.Size(); ++i) {
        const Real w = p1.us[i].norm();
        EXPECT_NEAR((us0[i] - p1.us[i]).norm(), 0, 1e-15 * w) << i;
        const Vec2 hindered = p1.us[i] * std::pow(1 - set.p.c[i], n);
        EXPECT_NEAR((set.p.us[i] - hindered).norm(), 0, 1e-15 * w) << i;
    }
    EXPECT_EQ(set.p.us.back(), Vec2::Zero());
}

/// F_ab for every fluid pair a < b of the set after the model's Velocities and PrepareFlux.
void ExpectSymmetricFlux(SettlingModelKind kind, Real cLo, Real cHi) {
    Set set(kind, 12, cLo, cHi);
    set.p.accel[2] = Vec2(3, -1);  // Model-2: tilt some settling velocities
    set.p.accel[5] = Vec2(-2, 4);
    const auto model = MakeSettlingModel(kind);
    SedimentWork w;
    model->Velocities(set.Ctx(), set.p, w.us0);
    model->PrepareFlux(set.Ctx(), set.p, w);
    for (std::size_t a = 0; a + 1 < set.p.Size(); ++a) {
        for (std::size_t b = a + 1; b + 1 < set.p.Size(); ++b) {
            const Vec2 fab = model->PairFlux(set.Ctx(), set.p, w, a, b);
            // The pair flux does not depend on the order: F_ab . grad_a W_ab = -F_ba .
            // grad_b W_ba, so the two halves of each transfer cancel exactly.
            EXPECT_EQ(fab, model->PairFlux(set.Ctx(), set.p, w, b, a)) << a << " " << b;
            EXPECT_TRUE(fab.allFinite());
        }
    }
}

TEST(SettlingModels, PairFluxIsOrderIndependent) {
    ExpectSymmetricFlux(SettlingModelKind::Model1, 0, 0.5);
    ExpectSymmetricFlux(SettlingModelKind::Model2, 0, 0.1);    // below the flux maximum
    ExpectSymmetricFlux(SettlingModelKind::Model2, 0.1, 0.6);  // across it (Godunov)
}

/// Two fluid particles, b straight above a, at rest under g = (0, -g).
struct Column {
    Set set{SettlingModelKind::Model1, 0, 0, 0};
    Column(SettlingModelKind kind, Real ca, Real cb) {
        set.s.sediment.model = kind;
        set.p = ParticleArrays();
        set.p.Add(Vec2(0, 0), ParticleType::Fluid, 1000, 0);
        set.p.Add(Vec2(0, 0.01), ParticleType::Fluid, 1000, 0);
        set.p.c[0] = ca;
        set.p.c[1] = cb;
    }
    Vec2 Flux(SedimentWork& w) {
        const auto model = MakeSettlingModel(set.s.sediment.model);
        model->Velocities(set.Ctx(), set.p, w.us0);
        model->PrepareFlux(set.Ctx(), set.p, w);
        return model->PairFlux(set.Ctx(), set.p, w, 0, 1);
    }
};

// Model-1 (Kristof's donor branch): the upper particle donates, F = C_upper u_s.
TEST(SettlingModels, Model1DonorIsUpSettling) {
    Column col(SettlingModelKind::Model1, 0.1, 0.3);
    SedimentWork w;
    const Vec2 f = col.Flux(w);
    EXPECT_EQ(f, Vec2(0.3 * col.set.p.us[0]));
    EXPECT_LT(f.y(), 0);
}

// Model-2 (eq. 6 per component): donor h(C_upper) below the flux maximum C = 1/(n+1); above
// it the Godunov flux (turbidity.md §1.3 caveat), unless sediment.flux = "donor".
TEST(SettlingModels, Model2GodunovAboveTheFluxMaximum) {
    const Real n = SedimentSettings().hinderedExponent;
    const Real cp = 1 / (n + 1), hp = cp * std::pow(1 - cp, n);
    auto h = [n](Real c) { return c * std::pow(1 - c, n); };
    {
        Column col(SettlingModelKind::Model2, 0.05, 0.1);  // both below: donor = upper
        SedimentWork w;
        const Vec2 f = col.Flux(w);
        EXPECT_EQ(f.y(), w.us0[0].y() * h(0.1));
        EXPECT_EQ(f.x(), 0);
    }
    {
        Column col(SettlingModelKind::Model2, 0.1, 0.5);  // C_u > C_p > C_d: the maximum
        SedimentWork w;
        const Vec2 godunov = col.Flux(w);
        EXPECT_EQ(godunov.y(), w.us0[0].y() * hp);
        col.set.s.sediment.flux = SettlingFlux::Donor;
        const Vec2 donor = col.Flux(w);
        EXPECT_EQ(donor.y(), w.us0[0].y() * h(0.5));
    }
    {
        Column col(SettlingModelKind::Model2, 0.5, 0.3);  // C_u <= C_d: min(h_u, h_d)
        SedimentWork w;
        const Vec2 f = col.Flux(w);
        EXPECT_EQ(f.y(), w.us0[0].y() * std::min(h(0.3), h(0.5)));
    }
}

/// A model defined only here: a uniform horizontal u_s = (wx, 0) and the central pair flux
/// F_ab = (C_a + C_b)/2 u_s, which neither built-in model uses.
class CentralTestModel final : public PairFluxModel<CentralTestModel> {
  public:
    static constexpr Real wx = 0.02;
    const char* Name() const override { return "central_test"; }
    DragLaw DefaultDrag() const override { return DragLaw::Stokes; }
    void Velocities(const StageContext&, ParticleArrays& p, std::vector<Vec2>& us0) const override {
        us0.assign(p.Size(), Vec2::Zero());
        for (std::size_t i = 0; i < p.Size(); ++i)
            us0[i] = p.us[i] = IsFluidType(p.type[i]) ? Vec2(wx, 0) : Vec2(Vec2::Zero());
    }
    auto MakeFlux(const StageContext&, const ParticleArrays& p, const SedimentWork&) const {
        return [&p](std::size_t a, std::size_t b) -> Vec2 {
            return Real(0.5) * (p.c[a] + p.c[b]) * Vec2(wx, 0);
        };
    }
};

// AdvanceSediment runs a model it has never heard of through its own flux: the net rate of
// every fluid particle is -2 V0^2 sum_j F_ij . grad_i W_ij with the central F, and the total
// is conserved.
TEST(SettlingModels, TestModelTakesItsOwnFluxPath) {
    Set set(SettlingModelKind::Model1, 40, 0.05, 0.4, 11, Vec2(0.5, 0.5));  // wall out of reach
    set.s.sediment.latticeNormalisation = false;
    ParticleArrays& p = set.p;
    const std::vector<Real> c0 = p.c;
    SedimentWork w;
    w.owner.assign(p.Size(), -1);
    const std::vector<Vec2> uOld(p.Size(), Vec2::Zero());
    const CentralTestModel model;
    AdvanceSediment(set.Ctx(), model, ComputeLatticeFactors(set.k, set.d0), uOld, 1e-4, p, w);
    const Real v0 = set.d0 * set.d0, re = set.k.Support();
    const std::size_t n = p.Size() - 1;
    std::vector<Real> rate(n, 0);
    Real scale = 0, before = 0, after = 0;
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = 0; j < n; ++j) {
            const Real r = (p.x[i] - p.x[j]).norm();
            if (j == i || r >= re) continue;
            const Vec2 f = Real(0.5) * (c0[i] + c0[j]) * Vec2(CentralTestModel::wx, 0);
            rate[i] += -2 * v0 * v0 * f.dot(set.k.dWOverR(r) * (p.x[i] - p.x[j]));
        }
        scale = std::max(scale, std::abs(rate[i]));
        before += c0[i];
        after += p.c[i];
    }
    ASSERT_GT(scale, 0);
    for (std::size_t i = 0; i < n; ++i) EXPECT_NEAR(w.dVol[i], rate[i], 1e-12 * scale) << i;
    EXPECT_NEAR(after, before, 1e-14 * before);
    EXPECT_EQ(p.deposit.back(), 0);
}

// The built-in models conserve sum C through the hook (no bed within reach).
TEST(SettlingModels, TransfersConserveVolume) {
    for (const SettlingModelKind kind : {SettlingModelKind::Model1, SettlingModelKind::Model2}) {
        Set set(kind, 40, 0.05, 0.4, 5, Vec2(0.5, 0.5));
        SedimentWork w;
        w.owner.assign(set.p.Size(), -1);
        const std::vector<Vec2> uOld(set.p.Size(), Vec2::Zero());
        Real before = 0, after = 0, moved = 0;
        for (std::size_t i = 0; i + 1 < set.p.Size(); ++i) before += set.p.c[i];
        AdvanceSediment(set.Ctx(), *MakeSettlingModel(kind), ComputeLatticeFactors(set.k, set.d0),
                        uOld, 0.01, set.p, w);
        for (std::size_t i = 0; i + 1 < set.p.Size(); ++i) {
            after += set.p.c[i];
            moved += std::abs(w.dVol[i]);
        }
        EXPECT_GT(moved, 0) << SettlingModelName(kind);
        EXPECT_NEAR(after, before, 1e-14 * before) << SettlingModelName(kind);
    }
}

// The wall law shared by the k-epsilon wall functions and the Shields number.
TEST(WallLaw, SharedBySublayerLogLayerAndShields) {
    const Real nu = 1e-6, kappa = 0.4, e = 9.0;
    // Log layer: the fixed point satisfies the law.
    const WallFriction log = SmoothWallFriction(0.3, 2e-3, nu, kappa, e);
    EXPECT_TRUE(log.logLayer);
    EXPECT_NEAR(0.3 / log.uTau, std::log(e * 2e-3 * log.uTau / nu) / kappa, 1e-9);
    EXPECT_EQ(FrictionVelocity(0.3, 2e-3, nu, kappa, e), log.uTau);
    // Viscous sublayer.
    const WallFriction visc = SmoothWallFriction(1e-3, 1e-3, nu, kappa, e);
    EXPECT_FALSE(visc.logLayer);
    EXPECT_EQ(visc.uTau, std::sqrt(nu * 1e-3 / 1e-3));
    EXPECT_EQ(SmoothWallFriction(0, 1e-3, nu, kappa, e).uTau, 0);
    // The Shields number of the smooth law is u_tau^2 / ((s - 1) g d50) in the log layer and
    // nu u_t / y / ((s - 1) g d50) in the sublayer.
    SedimentSettings sed;
    sed.pickup.shields = ShieldsMethod::LogSmooth;
    const Real s = 3.22;
    EXPECT_EQ(ShieldsNumber(sed, 0.3, 2e-3, s, kG, nu),
              log.uTau * log.uTau / ((s - 1) * kG * sed.d50));
    EXPECT_EQ(ShieldsNumber(sed, 1e-3, 1e-3, s, kG, nu),
              nu * 1e-3 / 1e-3 / ((s - 1) * kG * sed.d50));
    // nu = 0 (water.viscosity allows it): y+ is not a number. Each call site keeps its old
    // result: the Shields number the (zero) viscous one, the k-epsilon u_tau NaN.
    const int traps = fegetexcept();
    fedisableexcept(FE_ALL_EXCEPT);
    const WallFriction inviscid = SmoothWallFriction(0.3, 2e-3, 0, kappa, e);
    const Real tau0 = ShieldsNumber(sed, 0.3, 2e-3, s, kG, 0);
    feclearexcept(FE_ALL_EXCEPT);
    feenableexcept(traps);
    EXPECT_FALSE(inviscid.logLayer);
    EXPECT_TRUE(std::isnan(inviscid.uTau));
    EXPECT_EQ(tau0, 0);
}

}  // namespace
}  // namespace nigori

// Outlets (issue 17 item 4): fluid that passes an [[outlet]] segment is removed, and the sediment
// it carries is booked as carried out, so the budget stays at round-off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "case/case_loader.h"
#include "core/simulation.h"
#include "tests/support/case_errors.h"

namespace nigori {
namespace {

// A turbid column collapses along a floor that runs on past a vertical outlet at x = 0.3 m.
TEST(Outlet, FluidPassingItIsRemovedAndItsSedimentBooked) {
    SimulationSettings s;
    s.particles.spacing = 0.01;
    FluidBlock column{"column", Vec2(0, 0), Vec2(0.15, 0.15), 1000.0};
    column.concentration = 0.02;
    s.fluidBlocks.push_back(column);
    s.walls.push_back({"tank", {Vec2(0, 0.4), Vec2(0, 0), Vec2(0.8, 0)}, true});
    OutletSettings outlet;
    outlet.name = "end";
    outlet.a = Vec2(0.3, 0);  // walked upwards: the fluid (x < 0.3) on its left
    outlet.b = Vec2(0.3, 0.3);
    s.outlets.push_back(outlet);
    s.sediment.model = SettlingModelKind::Model1;
    Simulation sim(s);
    const ParticleArrays& p = sim.Particles();
    const int n0 = sim.NumFluid();
    Real worst = 0;
    while (sim.Time() < 0.6 - 1e-12) {
        ASSERT_EQ(sim.Step(0.6 - sim.Time()), StepOk);
        worst = std::max(worst, std::abs(sim.Diagnose().sedimentMassError));
        for (std::size_t i = 0; i < p.Size(); ++i) {
            if (p.Type(i) != ParticleType::Fluid) continue;
            EXPECT_FALSE(p.x[i].x() > 0.3 + 1e-12 && p.x[i].y() < 0.3 && p.x[i].y() > 0)
                << "fluid past the outlet at " << p.x[i].transpose() << ", t = " << sim.Time();
        }
    }
    const Real out = sim.RetiredVolume();
    std::printf(
        "  outlet: %d of %d fluid particles removed, %.3e m^3/m of sediment carried out, "
        "largest budget error %.1e\n",
        n0 - sim.NumFluid(), n0, out, worst);
    EXPECT_GT(n0 - sim.NumFluid(), n0 / 10) << "the surge should have reached the outlet";
    EXPECT_GT(out, 0);
    EXPECT_LT(worst, 1e-12);
}

TEST(Outlet, BadOutletIsRefusedNamingTheKey) {
    const std::string head =
        "schema_version = 1\n[particles]\nspacing = 0.01\n[[fluid]]\n"
        "box = [0.0, 0.0, 0.1, 0.1]\n[[outlet]]\n";
    std::string e = testing::CaseErrorOf(head + "points = [[0.2, 0.0]]\n", "outlet.toml");
    EXPECT_NE(e.find("outlet.toml:7"), std::string::npos) << e;
    EXPECT_NE(e.find("outlet[0].points"), std::string::npos) << e;
    EXPECT_NE(e.find("exactly 2 points"), std::string::npos) << e;
    e = testing::CaseErrorOf(head + "points = [[0.2, 0.0], [0.2, 0.0]]\n", "outlet.toml");
    EXPECT_NE(e.find("both points are"), std::string::npos) << e;
    const Case c = LoadCaseString(head + "points = [[0.2, 0.0], [0.2, 0.3]]\n", "outlet.toml");
    ASSERT_EQ(c.sim.outlets.size(), 1u);
    EXPECT_EQ(c.sim.outlets[0].name, "outlet0");
    const std::string resolved = ResolvedToml(c);
    EXPECT_EQ(ResolvedToml(LoadCaseString(resolved, "r.toml")), resolved);
}

}  // namespace
}  // namespace nigori

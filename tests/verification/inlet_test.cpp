// Inlets (issue 17 item 4): an [[inlet]] delivers its volume flux row by row from a buffer
// behind its segment, the volume and sediment budgets close to round-off with the inflow booked,
// and a bad inlet is refused naming the key.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "case/case_loader.h"
#include "core/geometry.h"
#include "core/simulation.h"
#include "tests/support/case_errors.h"
#include "tests/support/test_cases.h"
#include "tests/support/turbidity_inflow.h"

namespace nigori {
namespace {

Real OpenBoundaryColumn(const Diagnostics& d, const std::string& name) {
    for (const auto& [key, value] : d.openBoundary)
        if (key == name) return value;
    ADD_FAILURE() << "no column " << name;
    return Real(NAN);
}

// Clear and turbid inflow at 0.1 m/s into still water: a row of 5 particles enters every
// d0 / U = 0.1 s, the first when the buffer has moved half a spacing.
TEST(Inlet, DeliversItsFluxAndClosesTheBudgets) {
    const Real d0 = 0.01, speed = 0.1, end = 0.93;
    const SimulationSettings s = testing::TurbidInflow(d0, speed);
    Simulation sim(s);
    const ParticleArrays& p = sim.Particles();
    const int n0 = sim.NumFluid();
    const std::size_t built = p.Size();
    Real worstSediment = 0, worstVolume = 0;
    while (sim.Time() < end - 1e-12) {
        ASSERT_EQ(sim.Step(end - sim.Time()), StepOk) << "t = " << sim.Time();
        const Diagnostics d = sim.Diagnose();
        worstSediment = std::max(worstSediment, std::abs(d.sedimentMassError));
        worstVolume = std::max(worstVolume, std::abs(OpenBoundaryColumn(d, "volume_error")));
        for (std::size_t i = 0; i < p.Size(); ++i) {
            if (p.Type(i) != ParticleType::Fluid) continue;
            EXPECT_FALSE(p.x[i].x() < -1e-12 && p.x[i].y() < 0.05)
                << "fluid behind the inlet at " << p.x[i].transpose() << ", t = " << sim.Time();
        }
    }
    const int columns = s.inlets[0].Columns(d0);
    const auto rows = static_cast<std::int64_t>(std::floor(speed * end / d0 + 0.5));
    const std::int64_t made = sim.Counters().inflowParticles;
    const Diagnostics d = sim.Diagnose();
    Real reach = 0, inflowSpeed = 0;
    int nearInlet = 0;
    const auto blocks = static_cast<std::int32_t>(s.fluidBlocks.size());
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid || p.group[i] < blocks) continue;
        reach = std::max(reach, p.x[i].x());
        if (p.x[i].x() < 2 * d0) {
            inflowSpeed += p.u[i].x();
            ++nearInlet;
        }
    }
    inflowSpeed /= std::max(1, nearInlet);
    std::printf(
        "  inlet: %lld fluid particles made (%d columns x %lld rows), inflow %.4e m^2/m, "
        "sediment in %.4e m^3/m; worst |volume error| %.1e m^2/m, worst sediment budget error "
        "%.1e; the inflow reaches x = %.3f m, u = %.4f m/s within 2 d0 of the inlet\n",
        static_cast<long long>(made), columns, static_cast<long long>(rows),
        OpenBoundaryColumn(d, "inflow_volume"), OpenBoundaryColumn(d, "sediment_inflow"),
        worstVolume, worstSediment, reach, inflowSpeed);
    EXPECT_EQ(columns, 5);
    EXPECT_EQ(made, columns * rows);
    EXPECT_EQ(sim.NumFluid(), n0 + made);  // nothing left the tank
    EXPECT_EQ(p.Size(), built + static_cast<std::size_t>(made));
    EXPECT_NEAR(OpenBoundaryColumn(d, "inflow_volume"), made * d0 * d0, 1e-15);
    EXPECT_NEAR(OpenBoundaryColumn(d, "sediment_inflow"), made * d0 * d0 * 0.02, 1e-15);
    EXPECT_EQ(worstVolume, 0);
    EXPECT_LT(worstSediment, 1e-12);
    // The inflow moves into the tank at about the inlet's speed.
    EXPECT_GT(reach, Real(0.5) * speed * end);
    EXPECT_NEAR(inflowSpeed, speed, Real(0.2) * speed);
}

TEST(Inlet, SpeedFromFluxStartRampAndStop) {
    InletSettings in;
    in.a = Vec2(0, 0.05);
    in.b = Vec2(0, 0);
    in.flux = 0.004;  // m^2/s through 5 columns of 1 cm: 0.08 m/s
    EXPECT_EQ(in.Columns(0.01), 5);
    EXPECT_NEAR(in.FullSpeed(0.01), 0.08, 1e-15);
    EXPECT_EQ(in.Normal(), Vec2(1, 0));
    in.start = 1;
    in.ramp = 0.5;
    in.stop = 3;
    EXPECT_EQ(in.Displacement(0.5, 0.01), 0);
    EXPECT_NEAR(in.Displacement(1.25, 0.01), 0.08 * 0.25 * 0.25 / 1.0, 1e-15);  // u t^2 / 2T
    EXPECT_NEAR(in.Displacement(2, 0.01), 0.08 * (0.25 + 0.5), 1e-15);
    EXPECT_NEAR(in.Displacement(5, 0.01), 0.08 * (0.25 + 1.5), 1e-15);  // stopped at 3 s
    EXPECT_TRUE(in.ActiveAfter(2.9));
    EXPECT_FALSE(in.ActiveAfter(3));

    // Before it starts the buffer is a closed wall: no fluid is made.
    SimulationSettings s = testing::TurbidInflow(0.01, 0.1);
    s.inlets[0].start = 0.2;
    Simulation sim(s);
    while (sim.Time() < 0.2 - 1e-12) ASSERT_EQ(sim.Step(0.2 - sim.Time()), StepOk);
    EXPECT_EQ(sim.Counters().inflowParticles, 0);
    while (sim.Time() < 0.27 - 1e-12) ASSERT_EQ(sim.Step(0.27 - sim.Time()), StepOk);
    EXPECT_EQ(sim.Counters().inflowParticles, 5);  // one row after half a spacing (0.05 s)
}

TEST(Inlet, BadInletIsRefusedNamingTheKey) {
    const std::string head =
        "schema_version = 1\n[particles]\nspacing = 0.01\n[[fluid]]\n"
        "box = [0.0, 0.0, 0.5, 0.2]\n[[wall]]\npoints = [[-0.1, 0.0], [0.5, 0.0], "
        "[0.5, 0.4]]\n[[wall]]\nname = \"end\"\npoints = [[0.0, 0.4], [0.0, 0.05]]\n"
        "[[inlet]]\n";
    const std::string good = "points = [[0.0, 0.05], [0.0, 0.0]]\n";
    std::string e = testing::CaseErrorOf(head + good + "velocity = 0.1\nflux = 0.005\n", "in.toml");
    EXPECT_NE(e.find("inlet[0].flux"), std::string::npos) << e;
    EXPECT_NE(e.find("not both"), std::string::npos) << e;
    e = testing::CaseErrorOf(head + good, "in.toml");
    EXPECT_NE(e.find("inlet[0].points"), std::string::npos) << e;
    EXPECT_NE(e.find("inlet[].velocity (m/s) or inlet[].flux"), std::string::npos) << e;
    e = testing::CaseErrorOf(head + good + "velocity = 0.1\nstart = 1.0\nstop = 0.5\n", "in.toml");
    EXPECT_NE(e.find("inlet[0].stop"), std::string::npos) << e;
    // Walked the other way: the buffer would lie in the tank's fluid.
    e = testing::CaseErrorOf(head + "points = [[0.0, 0.0], [0.0, 0.05]]\nvelocity = 0.1\n",
                             "in.toml");
    EXPECT_NE(e.find("in.toml:12"), std::string::npos) << e;
    EXPECT_NE(e.find("faces the wrong way"), std::string::npos) << e;
    // Through the end wall rather than its opening.
    e = testing::CaseErrorOf(head + "points = [[0.0, 0.2], [0.0, 0.15]]\nvelocity = 0.1\n",
                             "in.toml");
    EXPECT_NE(e.find("overlaps wall 'end'"), std::string::npos) << e;
    e = testing::CaseErrorOf(head + good +
                                 "velocity = 0.1\n[domain]\nlower = [-0.02, -0.1]\n"
                                 "upper = [0.6, 0.5]\n",
                             "in.toml");
    EXPECT_NE(e.find("outside the domain"), std::string::npos) << e;
    e = testing::CaseErrorOf(head + good + "velocity = 0.1\n[pressure]\nwall = \"ppe_rows\"\n",
                             "in.toml");
    EXPECT_NE(e.find("pressure.wall = \"extrapolated\""), std::string::npos) << e;
    e = testing::CaseErrorOf(head + "points = [[0.0, 0.05], [0.0, 0.045]]\nvelocity = 0.1\n",
                             "in.toml");
    EXPECT_NE(e.find("shorter than one particle spacing"), std::string::npos) << e;
    // A mistyped point (the fuzzer's 1_000_000): refused before its buffer is allocated.
    e = testing::CaseErrorOf(head + "points = [[0.0, 1_000_000], [0.0, 0.0]]\nvelocity = 0.1\n",
                             "in.toml");
    EXPECT_NE(e.find("inlet[0].points"), std::string::npos) << e;
    EXPECT_NE(e.find("its buffer would hold 3e+08 particles (3 rows"), std::string::npos) << e;

    const Case c = LoadCaseString(head + good + "flux = 0.005\nconcentration = 0.01\n", "in.toml");
    ASSERT_EQ(c.sim.inlets.size(), 1u);
    EXPECT_EQ(c.sim.inlets[0].name, "inlet0");
    const std::string resolved = ResolvedToml(c);
    EXPECT_EQ(ResolvedToml(LoadCaseString(resolved, "r.toml")), resolved);
}

// cases/turbidity_inflow.toml as shipped, with each settling model for its first 1.6 s: the
// inflow enters as a bottom current, both budgets close to round-off, and the models differ.
// (To 1.5 s, the eighth row crossed the inlet exactly at the end: in or not by round-off.)
TEST(TurbidityInflowCase, BothSettlingModelsCloseTheBudgets) {
    std::uint64_t hash[2] = {0, 0};
    int m = 0;
    for (const char* model : {"model_1", "model_2"}) {
        const testing::InflowRun r =
            testing::RunTurbidityInflow(1.6, {std::string("sediment.model=\"") + model + "\""});
        ASSERT_TRUE(r.ok) << model;
        std::printf(
            "  turbidity_inflow, %s, t = 1.6 s: %lld particles in, front at x = %.3f m, deposit "
            "%.3e m^3/m, worst |sediment budget error| %.1e, worst |volume error| %.1e m^2/m\n",
            model, static_cast<long long>(r.inflowParticles), r.front.back(), r.deposited,
            r.worstSedimentError, r.worstVolumeError);
        // 4 columns; a row every d0 / U = 0.2 s, the first at 0.1 s: 8 rows by t = 1.6 s.
        EXPECT_EQ(r.inflowParticles, 4 * 8) << model;
        EXPECT_LT(r.worstSedimentError, 1e-12) << model;
        EXPECT_EQ(r.worstVolumeError, 0) << model;
        EXPECT_GT(r.front.back(), 0.05) << model << ": the inflow should run along the bed";
        EXPECT_GT(r.deposited, 0) << model;
        hash[m++] = r.hash;
    }
    EXPECT_NE(hash[0], hash[1]);
}

}  // namespace
}  // namespace nigori

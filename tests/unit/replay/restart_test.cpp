// Exact restart: a run restored from its checkpoint at step k and run to step N has the state
// hash and the energy budget (the energy.csv row) of the uninterrupted run to N, with 1 and
// with 2 threads; and 1 and 2 threads agree.
//
// The cases are a list (RestartCases below): add a case there to give it these guarantees.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "io/energy_writer.h"
#include "replay/checkpoint.h"
#include "tests/support/test_cases.h"

namespace nigori {
namespace {

/// A case for the restart guarantees.
struct RestartCase {
    std::string name;  ///< test name suffix (letters, digits, _)
    SimulationSettings settings;
    int restartStep = 12;  ///< k: where the checkpoint is taken
    int endStep = 36;      ///< N
};

void PrintTo(const RestartCase& c, std::ostream* os) { *os << c.name; }

/// A turbid dam break with k-epsilon and pick-up: every sediment state field takes part.
SimulationSettings Turbid(SettlingModelKind model) {
    SimulationSettings s = testing::DamBreak(8);
    s.fluidBlocks[0].concentration = 0.1351;
    s.sediment.model = model;
    s.sediment.pickup.enabled = true;
    s.turbulence.model = TurbulenceModelKind::KEpsilon;
    return s;
}

/// The same with three grain-size classes (one of its own density): every class array takes
/// part (issue 16).
SimulationSettings ThreeClasses(SettlingModelKind model) {
    SimulationSettings s = Turbid(model);
    s.sediment.classes = {
        {"fine", 80e-6, 0.2, 0}, {"mid", 110e-6, 0.5, 0}, {"coarse", 150e-6, 0.3, 2650}};
    return s;
}

/// The dam break with a gate that lifts (wall[].motion) at the coarse spacing of these cases:
/// the restart must place the gate where the uninterrupted run has it.
SimulationSettings GateDamBreak() {
    SimulationSettings s = testing::DamBreak(8);
    WallPolyline gate;
    gate.name = "gate";
    gate.points = {Vec2(0.146, 0), Vec2(0.146, 0.35)};
    gate.motion.velocity = Vec2(0, 1.5);
    gate.motion.stop = 0.1;
    s.walls.push_back(gate);
    return s;
}

std::vector<RestartCase> RestartCases() {
    return {
        {"DamBreak", testing::DamBreak(8), 12, 36},
        {"DamBreakPpeRows",
         [] {
             SimulationSettings s = testing::DamBreak(8);
             s.pressure.wall = WallPressure::PpeRows;
             return s;
         }(),
         12, 36},
        // The surface particles' Dirichlet values come from the step's own moments.
        {"DamBreakHalfSpacingSurfacePressure",
         [] {
             SimulationSettings s = testing::DamBreak(8);
             s.pressure.surfacePressure = PressureSettings::SurfacePressure::HalfSpacing;
             return s;
         }(),
         12, 36},
        {"TurbidModel1", Turbid(SettlingModelKind::Model1), 12, 36},
        {"TurbidModel2", Turbid(SettlingModelKind::Model2), 12, 36},
        // Durbin's limit rewrites nu_t inside the k-epsilon walk that reads the neighbours'.
        {"TurbidRealizableKEpsilon",
         [] {
             SimulationSettings s = Turbid(SettlingModelKind::Model2);
             s.turbulence.realizability = true;
             return s;
         }(),
         12, 36},
        {"ThreeClassesModel1", ThreeClasses(SettlingModelKind::Model1), 12, 36},
        {"ThreeClassesModel2", ThreeClasses(SettlingModelKind::Model2), 12, 36},
        {"MovingGate", GateDamBreak(), 12, 36},
        {"PeriodicTurbidChannel", testing::PeriodicTurbidChannel(), 12, 36},
        // The inlet has made fluid before the checkpoint and makes more after it: the state
        // restored holds more particles than the case builds.
        {"TurbidInflow", testing::TurbidInflow(), 12, 36},
    };
}

/// Steps are capped to land on multiples of this (s), as the run driver lands on output
/// times; the cap is a function of the time alone, as there.
constexpr Real CapEvery = 0.004;

StepStatus StepTo(Simulation& sim) {
    const Real t = sim.Time();
    const Real next = (std::floor(t / CapEvery + Real(1e-6)) + 1) * CapEvery;
    return sim.Step(next - t);
}

/// Sets the OpenMP thread count for a scope.
class Threads {
  public:
    explicit Threads(int n) : previous(omp_get_max_threads()) { omp_set_num_threads(n); }
    ~Threads() { omp_set_num_threads(previous); }
    Threads(const Threads&) = delete;
    Threads& operator=(const Threads&) = delete;

  private:
    int previous;
};

struct RestartResult {
    std::uint64_t uninterrupted = 0;  ///< hash at N, run straight through
    std::uint64_t restarted = 0;      ///< hash at N, restored from the checkpoint at k
    std::uint64_t atCheckpoint = 0;   ///< hash at k
    /// The energy.csv rows at N (shortest round-trip text: equal strings are equal bits).
    std::string energyUninterrupted, energyRestarted;
};

/// Runs c to N straight through (taking the checkpoint bytes at k on the way), then builds a
/// fresh Simulation, restores the decoded checkpoint and runs it to N, with `threads` threads.
RestartResult RunRestart(const RestartCase& c, int threads) {
    const Threads scope(threads);
    RestartResult r;
    std::string bytes;
    {
        Simulation sim(c.settings);
        for (int i = 0; i < c.endStep; ++i) {
            if (i == c.restartStep) {
                bytes = EncodeCheckpoint(CaptureCheckpoint(sim, "case text"));
                r.atCheckpoint = sim.StateHash();
            }
            EXPECT_EQ(StepStatus(StepTo(sim) & (NonFinite | TimeStepTooSmall)), StepOk);
        }
        r.uninterrupted = sim.StateHash();
        r.energyUninterrupted = EnergyWriter::Row(sim.Energy());
    }
    Simulation sim(c.settings);
    RestoreCheckpoint(DecodeCheckpoint(bytes, c.name), sim, c.name);
    EXPECT_EQ(sim.StateHash(), r.atCheckpoint);
    EXPECT_EQ(sim.StepCount(), c.restartStep);
    while (sim.StepCount() < c.endStep) StepTo(sim);
    r.restarted = sim.StateHash();
    r.energyRestarted = EnergyWriter::Row(sim.Energy());
    return r;
}

class ReplayRestart : public ::testing::TestWithParam<RestartCase> {};

TEST_P(ReplayRestart, RestartFromCheckpointMatchesUninterruptedRunWithOneThread) {
    const RestartResult r = RunRestart(GetParam(), 1);
    EXPECT_NE(r.uninterrupted, r.atCheckpoint);
    EXPECT_EQ(r.restarted, r.uninterrupted);
    EXPECT_EQ(r.energyRestarted, r.energyUninterrupted);
}

TEST_P(ReplayRestart, RestartFromCheckpointMatchesUninterruptedRunWithTwoThreads) {
    const RestartResult r = RunRestart(GetParam(), 2);
    EXPECT_EQ(r.restarted, r.uninterrupted);
    EXPECT_EQ(r.energyRestarted, r.energyUninterrupted);
}

TEST_P(ReplayRestart, OneAndTwoThreadsGiveTheSameStateHash) {
    const RestartCase& c = GetParam();
    std::uint64_t hash[2] = {0, 0};
    std::string energy[2];
    for (const int threads : {1, 2}) {
        const Threads scope(threads);
        Simulation sim(c.settings);
        for (int i = 0; i < c.endStep; ++i) StepTo(sim);
        hash[threads - 1] = sim.StateHash();
        energy[threads - 1] = EnergyWriter::Row(sim.Energy());
    }
    EXPECT_EQ(hash[0], hash[1]);
    EXPECT_EQ(energy[0], energy[1]);
}

/// A checkpoint taken at the first restart point the run reaches by itself (no capture has
/// made it one: CaptureCheckpoint's mark is then a no-op) continues as a run that took no
/// checkpoint at all: the multigrid hierarchy kept between steps (pressure.amg_reuse) is
/// built anew there in both.
TEST_P(ReplayRestart, ANaturalRestartPointContinuesAsARunThatTookNoCheckpoint) {
    const RestartCase& c = GetParam();
    const Threads scope(2);
    std::uint64_t straight = 0;
    {
        Simulation sim(c.settings);
        for (int i = 0; i < c.endStep; ++i) StepTo(sim);
        straight = sim.StateHash();
    }
    std::string bytes;
    int kept = 0;  // steps after which the hierarchy was kept: else the test proves nothing
    std::int64_t at = -1;
    {
        Simulation sim(c.settings);
        for (int i = 0; i < c.endStep; ++i) {
            if (i >= c.restartStep && at < 0 && sim.AtRestartPoint()) {
                bytes = EncodeCheckpoint(CaptureCheckpoint(sim, "case text"));
                at = sim.StepCount();
            }
            if (!sim.AtRestartPoint()) ++kept;
            StepTo(sim);
        }
        EXPECT_EQ(sim.StateHash(), straight);
    }
    ASSERT_GE(at, 0) << "no restart point from step " << c.restartStep;
    EXPECT_GT(kept, 0);
    Simulation sim(c.settings);
    RestoreCheckpoint(DecodeCheckpoint(bytes, c.name), sim, c.name);
    while (sim.StepCount() < c.endStep) StepTo(sim);
    EXPECT_EQ(sim.StateHash(), straight);
}

INSTANTIATE_TEST_SUITE_P(Cases, ReplayRestart, ::testing::ValuesIn(RestartCases()),
                         [](const ::testing::TestParamInfo<RestartCase>& param) {
                             return param.param.name;
                         });

}  // namespace
}  // namespace nigori

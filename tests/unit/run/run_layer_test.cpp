// The run layer on its own: the step schedule, the run-directory layout, starting from a case
// or a checkpoint (overrides, refused state keys, exact continuation), the output registry and
// the driver loop's stopping rules.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "../replay/replay_test_support.h"
#include "case/case_error.h"
#include "case/case_loader.h"
#include "io/energy_writer.h"
#include "run/driver.h"
#include "run/outputs.h"
#include "run/run_directory.h"
#include "run/schedule.h"
#include "run/start.h"

namespace nigori {
namespace {

namespace fs = std::filesystem;
using replaytest::TempDir;

/// A coarse turbid lock (about 300 particles): sediment, a current front, every output.
Case SmallTurbidCase(const std::string& extra = "") {
    return LoadCaseString(
        "schema_version = 1\n"
        "name = \"small_turbid\"\n"
        "[particles]\nspacing = 0.02\n"
        "[time]\nend = 1.0\n"
        "[sediment]\nmodel = \"model_2\"\n"
        "[output]\nfield_every = 0.025\ndiagnostics_every = 0.01\ncheckpoint_every = 0.02\n" +
            extra +
            "[[fluid]]\nbox = [0.0, 0.0, 0.1, 0.1]\nconcentration = 0.05\n"
            "[[fluid]]\nbox = [0.1, 0.0, 0.4, 0.1]\n"
            "[[wall]]\npoints = [[0.0, 0.2], [0.0, 0.0], [0.4, 0.0], [0.4, 0.2]]\n"
            "[[probe]]\nkind = \"current_front\"\nthreshold = 0.01\n",
        "small_turbid.toml");
}

void Touch(const fs::path& p) { std::ofstream(p) << "x"; }

TEST(StepSchedule, LandsOnEveryOutputTimeAndTheEnd) {
    const Case c = SmallTurbidCase();  // fields every 0.025 s, diagnostics every 0.01 s
    StepSchedule s(c, 0);
    EXPECT_DOUBLE_EQ(s.Next(1.0), 0.01);
    EXPECT_DOUBLE_EQ(s.Next(0.004), 0.004);  // the end first
    s.Advance(0.01);
    EXPECT_DOUBLE_EQ(s.Next(1.0), 0.02);
    s.Advance(0.02);
    EXPECT_DOUBLE_EQ(s.Next(1.0), 0.025);
    s.Advance(0.025);
    EXPECT_DOUBLE_EQ(s.Next(1.0), 0.03);
    // A time short of a landing time by a rounding error counts as there.
    s.Advance(0.03 - 1e-15);
    EXPECT_DOUBLE_EQ(s.Next(1.0), 0.04);
    // The schedule is a function of the time alone: one made at 0.03 agrees.
    EXPECT_DOUBLE_EQ(StepSchedule(c, 0.03).Next(1.0), 0.04);
    // Checkpoints never shorten a step.
    EXPECT_DOUBLE_EQ(StepSchedule(c, 0.0355).Next(1.0), 0.04);
    // An end on an output time lands on the clock's value of it, bit for bit: 35 * 0.01 is
    // 0.35000000000000003, not the literal 0.35 (a run to --until 0.35 then stops where the
    // uninterrupted one passes, and its resumption continues bit for bit).
    const double clock = 35 * 0.01;
    ASSERT_NE(clock, 0.35);
    EXPECT_EQ(StepSchedule(c, 0.345).Next(0.35), clock);
    EXPECT_EQ(StepSchedule(c, 0.345).Next(1.0), clock);
    EXPECT_EQ(StepSchedule(c, 0.345).Next(0.349), 0.349);  // an end short of it stays the end
}

TEST(RunDirectory, NamesItsFilesAndRemovesOnlyStaleOnes) {
    TempDir tmp;
    const RunDirectory dir(tmp.path / "out");
    EXPECT_TRUE(RunDirectory::IsNewOrEmpty(dir.Root()));
    dir.Create();
    EXPECT_TRUE(fs::is_directory(dir.Fields()));
    EXPECT_TRUE(fs::is_directory(dir.Checkpoints()));
    EXPECT_EQ(dir.CheckpointPath(12).filename(), "checkpoint_0000000012.ckpt");
    EXPECT_EQ(dir.Diagnostics().filename(), "diagnostics.csv");
    Touch(dir.Fields() / "fields_00000001.h5");
    Touch(dir.Fields() / "fields.xmf");
    Touch(dir.Fields() / "notes.txt");
    Touch(dir.CheckpointPath(3));
    Touch(dir.CheckpointPath(1));
    Touch(dir.Checkpoints() / "checkpoint_0000000002.ckpt.damaged");
    EXPECT_FALSE(RunDirectory::IsNewOrEmpty(dir.Root()));
    const auto listed = dir.ListCheckpoints();
    ASSERT_EQ(listed.size(), 2u);
    EXPECT_EQ(listed[0].step, 1);
    EXPECT_EQ(listed[1].step, 3);
    EXPECT_EQ(RunDirectoryOf(listed[0].path), dir.Root().string());
    EXPECT_TRUE(RunDirectory::HoldsRun(dir.Root()));
}

TEST(RunDirectory, HoldsARunWhenAnyFileButTheLockIsInIt) {
    TempDir tmp;
    const RunDirectory dir(tmp.path / "out");
    EXPECT_FALSE(RunDirectory::HoldsRun(dir.Root()));  // not there
    dir.Create();
    Touch(RunDirectoryLock::PathOf(dir));
    fs::create_directories(dir.Replaced());
    Touch(dir.Replaced() / "diagnostics.csv");
    EXPECT_FALSE(RunDirectory::HoldsRun(dir.Root()));  // empty folders, the lock, .replaced
    Touch(dir.Fields() / "fields_00000001.h5");
    EXPECT_TRUE(RunDirectory::HoldsRun(dir.Root()));
    Touch(tmp.path / "file");
    EXPECT_TRUE(RunDirectory::HoldsRun(tmp.path / "file"));  // a file is not a new directory
}

TEST(RunDirectoryLock, OneWriterAtATimeAndAStaleLockIsTakenOver) {
    TempDir tmp;
    const RunDirectory dir(tmp.path / "out");
    {
        const RunDirectoryLock first(dir);
        EXPECT_TRUE(first.TakenOver().empty());
        std::ifstream in(RunDirectoryLock::PathOf(dir));
        std::string holder;
        std::getline(in, holder);
        EXPECT_NE(holder.find("pid " + std::to_string(getpid())), std::string::npos) << holder;
        try {
            const RunDirectoryLock second(dir);
            FAIL() << "two locks on one run directory";
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find("is in use by another nigori (pid "),
                      std::string::npos)
                << e.what();
        }
    }
    {
        const RunDirectoryLock again(dir);  // released in order: no note
        EXPECT_TRUE(again.TakenOver().empty());
    }
    // What a killed holder leaves: its line in a file nobody locks.
    std::ofstream(RunDirectoryLock::PathOf(dir)) << "pid 999999 on host gone since then\n";
    const RunDirectoryLock taken(dir);
    EXPECT_NE(taken.TakenOver().find("pid 999999 on host gone"), std::string::npos)
        << taken.TakenOver();
}

TEST(Start, OverridesAreCheckedAndStateKeysRefused) {
    const Case base = SmallTurbidCase();
    const ChangedCase changed = ApplyOverrides(base, {"time.cfl=0.05"}, "--set");
    ASSERT_EQ(changed.changes.size(), 1u);
    EXPECT_EQ(changed.changes[0].path, "time.cfl");
    EXPECT_EQ(changed.c.sourcePath, base.sourcePath);
    EXPECT_DOUBLE_EQ(static_cast<double>(changed.c.sim.time.cfl), 0.05);
    try {
        ApplyOverrides(base, {"particles.spacing=0.01", "time.cfl=0.05"}, "--set");
        FAIL() << "a state key was accepted";
    } catch (const StateKeysRefused& e) {
        ASSERT_EQ(e.keys.size(), 1u);
        EXPECT_EQ(e.keys[0].path, "particles.spacing");
        EXPECT_NE(std::string(e.what()).find("particles.spacing"), std::string::npos);
    }
    EXPECT_THROW(ApplyOverrides(base, {"time.cfl=-1"}, "--set"), CaseError);
}

TEST(Start, FromACheckpointContinuesBitForBit) {
    const Case c = SmallTurbidCase();
    RunStart a = StartFromCase(c);
    for (int k = 0; k < 4; ++k) a.sim->Step();
    const Checkpoint ck = CaptureCheckpoint(*a.sim, ResolvedToml(c));
    for (int k = 0; k < 4; ++k) a.sim->Step();

    RunStart b = StartFromCheckpoint(ck, "/runs/x/checkpoints/checkpoint_0000000004.ckpt");
    EXPECT_TRUE(b.changes.empty());
    ASSERT_TRUE(b.asParent.has_value());
    EXPECT_EQ(b.asParent->step, 4);
    EXPECT_EQ(b.asParent->stateHash, ck.stateHash);
    EXPECT_FALSE(b.inherited.has_value());
    for (int k = 0; k < 4; ++k) b.sim->Step();
    EXPECT_EQ(b.sim->StateHash(), a.sim->StateHash());

    // A branch with another settling model records the change and takes another path.
    RunStart m1 = StartFromCheckpoint(ck, "ck", {"sediment.model=\"model_1\""});
    ASSERT_EQ(m1.changes.size(), 1u);
    EXPECT_EQ(m1.asParent->changes.at(0).key, "sediment.model");
    for (int k = 0; k < 4; ++k) m1.sim->Step();
    EXPECT_NE(m1.sim->StateHash(), a.sim->StateHash());
    EXPECT_THROW(StartFromCheckpoint(ck, "ck", {"particles.spacing=0.01"}), StateKeysRefused);
}

/// Counts the driver's calls.
class Spy final : public Output {
  public:
    void Start(RunContext&) override { ++starts; }
    void AfterStep(RunContext&) override { ++after; }
    void Finish(RunContext&, bool interrupted_) override {
        ++finishes;
        interrupted = interrupted_;
    }
    void Failed(RunContext&) override { ++failures; }
    int starts = 0, after = 0, finishes = 0, failures = 0;
    bool interrupted = false;
};

struct Driven {
    DriveResult r;
    Spy* spy = nullptr;
    std::vector<std::unique_ptr<Output>> outputs;
};

Driven DriveSmall(Simulation& sim, const Case& c, const DriveLimits& limits) {
    Driven d;
    auto spy = std::make_unique<Spy>();
    d.spy = spy.get();
    d.outputs.push_back(std::move(spy));
    RunContext run(sim, c);
    StepSchedule schedule(c, sim.Time());
    d.r = Drive(run, schedule, d.outputs, limits);
    return d;
}

TEST(Driver, StopsAtTheEndTimeOnAnOutputTime) {
    const Case c = SmallTurbidCase();
    Simulation sim(c.sim);
    DriveLimits limits;
    limits.tEnd = 0.015;
    const Driven d = DriveSmall(sim, c, limits);
    EXPECT_NEAR(sim.Time(), 0.015, 1e-12);
    EXPECT_EQ(d.r.steps, sim.StepCount());
    EXPECT_EQ(d.spy->after, d.r.steps);
    EXPECT_EQ(d.spy->finishes, 1);
    EXPECT_FALSE(d.spy->interrupted);
    EXPECT_EQ(d.spy->starts, 0);  // the caller's
    EXPECT_FALSE(d.r.failed);
    EXPECT_GT(d.r.fluidParticleSteps, 0);
}

TEST(Driver, StopsAfterMaxStepsAndOnAnInterrupt) {
    const Case c = SmallTurbidCase();
    Simulation sim(c.sim);
    DriveLimits limits;
    limits.maxSteps = 3;
    Driven d = DriveSmall(sim, c, limits);
    EXPECT_EQ(d.r.steps, 3);
    EXPECT_EQ(sim.StepCount(), 3);

    int polls = 0;
    DriveLimits interrupted;
    interrupted.interrupted = [&] { return ++polls > 2; };
    d = DriveSmall(sim, c, interrupted);
    // It ends at the first restart point from the interrupt on (within amg_reuse - 1 steps),
    // where a checkpoint continues bit for bit.
    EXPECT_GE(d.r.steps, 2);
    EXPECT_LE(d.r.steps, 2 + c.sim.pressure.amgReuse - 1);
    EXPECT_TRUE(sim.AtRestartPoint());
    EXPECT_TRUE(d.r.interrupted);
    EXPECT_EQ(d.spy->finishes, 1);
    EXPECT_TRUE(d.spy->interrupted);
}

TEST(Driver, AFailedStepCallsFailedNotFinish) {
    Case c = SmallTurbidCase();
    c.sim.time.minDt = 1;                                 // every uncapped step is below it
    c.output.fieldEvery = c.output.diagnosticsEvery = 0;  // no landing times: no cap
    Simulation sim(c.sim);
    DriveLimits limits;
    limits.maxSteps = 10;
    const Driven d = DriveSmall(sim, c, limits);
    EXPECT_TRUE(d.r.failed);
    EXPECT_NE(d.r.failure & TimeStepTooSmall, 0u);
    EXPECT_EQ(d.r.steps, 0);
    EXPECT_EQ(d.spy->failures, 1);
    EXPECT_EQ(d.spy->finishes, 0);
    EXPECT_EQ(d.spy->after, 0);
}

TEST(Outputs, TheRegistryWritesEveryFileOfARunDirectory) {
    TempDir tmp;
    const RunDirectory dir(tmp.path / "out");
    dir.Create();
    const Case c = SmallTurbidCase();
    Simulation sim(c.sim);
    RunContext run(sim, c);
    RunOutputs outputs = MakeRunOutputs(dir, run, StartMode::Fresh, std::nullopt, "");
    ASSERT_NE(outputs.checkpoints, nullptr);
    for (auto& o : outputs.all) o->Start(run);
    StepSchedule schedule(c, 0);
    DriveLimits limits;
    limits.tEnd = 0.03;
    const DriveResult r = Drive(run, schedule, outputs.all, limits);
    EXPECT_FALSE(r.failed);
    for (const fs::path& p :
         {dir.Diagnostics(), dir.Front(), dir.Deposit(), dir.Fields() / "fields.xmf"})
        EXPECT_TRUE(fs::is_regular_file(p)) << p;
    // Checkpoints at 0.02 s and at the end; fields at 0, 0.025 and the end.
    EXPECT_EQ(dir.ListCheckpoints().size(), 2u);
    EXPECT_EQ(outputs.checkpoints->Written(), 2);
    EXPECT_EQ(outputs.checkpoints->Newest(), dir.CheckpointPath(sim.StepCount()).string());
    int fieldFiles = 0;
    for (const auto& e : fs::directory_iterator(dir.Fields()))
        fieldFiles += e.path().extension() == ".h5";
    EXPECT_EQ(fieldFiles, 3);
    // diagnostics.csv: the header and rows at 0, 0.01, 0.02, 0.03.
    std::ifstream in(dir.Diagnostics());
    int lines = 0;
    for (std::string line; std::getline(in, line);) ++lines;
    EXPECT_EQ(lines, 5);
}

/// The first column of every row of a CSV file (its header left out).
std::vector<std::string> FirstColumn(const fs::path& path, std::string* header) {
    std::ifstream in(path);
    std::vector<std::string> out;
    std::string line;
    std::getline(in, *header);
    while (std::getline(in, line)) out.push_back(line.substr(0, line.find(',')));
    return out;
}

TEST(Outputs, EnergyCsvHasTheContractColumnsAtTheDiagnosticsTimes) {
    TempDir tmp;
    const RunDirectory dir(tmp.path / "out");
    dir.Create();
    const Case c = SmallTurbidCase();
    Simulation sim(c.sim);
    RunContext run(sim, c);
    RunOutputs outputs = MakeRunOutputs(dir, run, StartMode::Fresh, std::nullopt, "");
    for (auto& o : outputs.all) o->Start(run);
    StepSchedule schedule(c, 0);
    DriveLimits limits;
    limits.tEnd = 0.035;
    ASSERT_FALSE(Drive(run, schedule, outputs.all, limits).failed);
    std::string header, diagnosticsHeader;
    const std::vector<std::string> times = FirstColumn(dir.Energy(), &header);
    EXPECT_EQ(header,
              "time,potential_energy,kinetic_energy,viscous_dissipation,ds_work,shifting_work,"
              "other_work,pressure_work,sediment_work,budget_error,gravity_work,budget_start,"
              "buoyant_potential_energy,buoyant_released,ds_work_buoyant,shifting_work_buoyant,"
              "other_work_buoyant,sediment_work_buoyant,buoyant_budget_error,"
              "projection_work_buoyant,buoyant_time_error");
    // Rows at 0, 0.01, 0.02, 0.03 and the end, 0.035: those of diagnostics.csv.
    EXPECT_EQ(times, FirstColumn(dir.Diagnostics(), &diagnosticsHeader));
    EXPECT_EQ(times.size(), 5u);
    // The last row is the state's report.
    std::ifstream in(dir.Energy());
    std::string line, last;
    while (std::getline(in, line)) last = line;
    EXPECT_EQ(last, EnergyWriter::Row(sim.Energy()));
    // Settling moves sediment down and deposits it: the suspension loses PE.
    EXPECT_GT(sim.Energy().budget.sediment, 0);
}

}  // namespace
}  // namespace nigori

// The McLeod study, coarse (cases/mcleod1999.toml at d0 = 2 cm): run to the shoreline
// arrival, branch Model-1 and Model-2 from that state, check the sediment budget against the
// released 2.90 kg/m, the front, the deposit and the shared branch point, then the report.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "case/case_loader.h"
#include "replay/checkpoint.h"
#include "replay_test_support.h"
#include "run/run.h"
#include "run/run_directory.h"

namespace nigori {
namespace {

using replaytest::Contains;
using replaytest::ReadFile;
namespace fs = std::filesystem;

const std::string CasePath = std::string(NIGORI_SOURCE_DIR) + "/cases/mcleod1999.toml";
const std::vector<std::string> Coarse = {"particles.spacing=0.02", "time.max_dt=0.004",
                                         "output.field_every=0.5", "output.checkpoint_every=0"};
constexpr double D0 = 0.02;

RunOptions Options(const fs::path& out, double until) {
    RunOptions opt;
    opt.outDir = out.string();
    opt.until = until;
    opt.threads = 2;
    opt.quiet = true;
    return opt;
}

/// The number in a cell; strtod, not stod, since stod refuses subnormal values (a deposit of
/// 1e-310 kg/m^2 far from the current).
double Number(const std::string& cell) { return std::strtod(cell.c_str(), nullptr); }

struct Csv {
    std::vector<std::string> header;
    std::vector<std::string> lines;              ///< data lines as written
    std::vector<std::vector<std::string>> rows;  ///< their cells
    std::size_t Column(const std::string& name) const {
        for (std::size_t k = 0; k < header.size(); ++k)
            if (header[k] == name) return k;
        ADD_FAILURE() << "no column " << name;
        return 0;
    }
    double Value(std::size_t row, const std::string& name) const {
        return Number(rows[row][Column(name)]);
    }
};

std::vector<std::string> Cells(const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    return cells;
}

Csv ReadCsv(const fs::path& path) {
    Csv c;
    std::stringstream ss(ReadFile(path));
    std::string line;
    if (std::getline(ss, line)) c.header = Cells(line);
    while (std::getline(ss, line)) {
        c.lines.push_back(line);
        c.rows.push_back(Cells(line));
    }
    return c;
}

/// A directory for the whole suite (TempDir names itself after the running test).
class SuiteDir {
  public:
    SuiteDir() : path(fs::temp_directory_path() / ("nigori_mcleod_" + std::to_string(getpid()))) {
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~SuiteDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    fs::path operator/(const std::string& name) const { return path / name; }
    fs::path path;
};

class McLeodStudy : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        dir = new SuiteDir();
        const Case c = LoadCaseFile(CasePath, Coarse);
        RunOptions opt = Options(*dir / "shoreline", -1);
        opt.stopAtFront = true;
        ASSERT_EQ(RunCase(c, opt), ExitOk);
        const auto files = ListCheckpoints((*dir / "shoreline" / "checkpoints").string());
        ASSERT_FALSE(files.empty());
        branchPoint = ReadCheckpointFile(files.back().path);
        for (const char* model : {"model_1", "model_2"}) {
            ASSERT_EQ(BranchRun(files.back().path, {std::string("sediment.model=") + model},
                                Options(*dir / model, branchPoint.counters.time + 2.0)),
                      ExitOk);
        }
    }
    static void TearDownTestSuite() {
        delete dir;
        dir = nullptr;
    }
    // One test runs all checks: ctest starts every test in a process of its own, and the
    // runs of the suite's set-up are the expensive part.
    static void ParentStopsWhenTheFrontReachesTheShoreline();
    static void BranchesStartFromTheSharedState();
    static void SedimentBudgetIsTheReleasedMass();
    static void FrontPassesTheShorelineAndAdvances();
    static void DepositIsNonNegativeAndIntegratesToTheDepositedVolume();
    static void ReportHasTheFiguresAndNumbers();
    static SuiteDir* dir;
    static Checkpoint branchPoint;
};
SuiteDir* McLeodStudy::dir = nullptr;
Checkpoint McLeodStudy::branchPoint;

void McLeodStudy::ParentStopsWhenTheFrontReachesTheShoreline() {
    const SimulationCounters& k = branchPoint.counters;
    ASSERT_GE(k.frontPassTime, 0) << "the front never reached the shoreline";
    EXPECT_EQ(k.frontPassTime, k.time);  // stopped after the very step that reached it
    const Csv front = ReadCsv(*dir / "shoreline" / "front.csv");
    ASSERT_EQ(front.header, (std::vector<std::string>{"time", "t_f", "x_front"}));
    ASSERT_GE(front.rows.size(), 3u);
    EXPECT_EQ(front.rows.front()[1], "");     // t_f is empty before the front passes
    EXPECT_LT(front.Value(0, "x_front"), 0);  // it starts at the gate, above the shoreline
    EXPECT_EQ(front.Value(front.rows.size() - 1, "t_f"), 0.0);
    EXPECT_GE(front.Value(front.rows.size() - 1, "x_front"), 0.0);
    std::printf("shoreline arrival at t = %.4f s (step %lld)\n", static_cast<double>(k.time),
                static_cast<long long>(k.step));
}

void McLeodStudy::BranchesStartFromTheSharedState() {
    const Csv parentDiag = ReadCsv(*dir / "shoreline" / "diagnostics.csv");
    const Csv parentFront = ReadCsv(*dir / "shoreline" / "front.csv");
    const Csv parentDeposit = ReadCsv(*dir / "shoreline" / "deposit.csv");
    ASSERT_FALSE(parentDeposit.rows.empty());
    const std::string lastTime = parentDeposit.rows.back()[0];
    std::vector<std::string> parentLastBlock;
    for (const std::string& l : parentDeposit.lines)
        if (Cells(l)[0] == lastTime) parentLastBlock.push_back(l);
    for (const char* model : {"model_1", "model_2"}) {
        const Csv diag = ReadCsv(*dir / model / "diagnostics.csv");
        ASSERT_FALSE(diag.lines.empty());
        EXPECT_EQ(diag.header, parentDiag.header);
        EXPECT_EQ(diag.lines.front(), parentDiag.lines.back()) << model;
        const Csv front = ReadCsv(*dir / model / "front.csv");
        EXPECT_EQ(front.lines.front(), parentFront.lines.back()) << model;
        const Csv deposit = ReadCsv(*dir / model / "deposit.csv");
        ASSERT_GE(deposit.lines.size(), parentLastBlock.size());
        EXPECT_EQ(std::vector<std::string>(
                      deposit.lines.begin(),
                      deposit.lines.begin() + static_cast<std::ptrdiff_t>(parentLastBlock.size())),
                  parentLastBlock)
            << model;
        const auto files = ListCheckpoints((*dir / model / "checkpoints").string());
        ASSERT_FALSE(files.empty());
        const Checkpoint last = ReadCheckpointFile(files.back().path);
        ASSERT_TRUE(last.parent.has_value());
        EXPECT_EQ(last.parent->stateHash, branchPoint.stateHash) << model;
        EXPECT_EQ(last.parent->time, branchPoint.counters.time) << model;
    }
    // And they part: the settling models give other states.
    const auto a = ListCheckpoints((*dir / "model_1" / "checkpoints").string());
    const auto b = ListCheckpoints((*dir / "model_2" / "checkpoints").string());
    EXPECT_NE(ReadCheckpointFile(a.back().path).stateHash,
              ReadCheckpointFile(b.back().path).stateHash);
}

void McLeodStudy::SedimentBudgetIsTheReleasedMass() {
    // 0.00667 m^3/m of turbid water at 1300 kg/m^3: C0 = 300 / 2220, grains 3220 kg/m^3.
    const double released = 0.00667 * (300.0 / 2220.0) * 3220.0;
    EXPECT_NEAR(released, 2.90, 0.005);
    for (const char* run : {"shoreline", "model_1", "model_2"}) {
        const Csv diag = ReadCsv(*dir / run / "diagnostics.csv");
        double worst = 0, worstConservation = 0;
        for (std::size_t r = 0; r < diag.rows.size(); ++r) {
            const double total = diag.Value(r, "sediment_mass");
            const double parts = 3220.0 * diag.Value(r, "suspended_volume") +
                                 diag.Value(r, "slope_deposit_mass") +
                                 diag.Value(r, "floor_deposit_mass");
            worst = std::max(worst, std::abs(parts - released) / released);
            EXPECT_NEAR(total, parts, 1e-12 * released) << run << " row " << r;
            worstConservation =
                std::max(worstConservation, std::abs(diag.Value(r, "sediment_mass_error")));
        }
        std::printf(
            "%s: budget (suspended + slope + floor deposit) vs released 2.90 kg/m: %.2e; "
            "sediment_mass_error %.2e\n",
            run, worst, worstConservation);
        EXPECT_LE(worst, 1e-3) << run;
        EXPECT_LE(worstConservation, 1e-12) << run;
    }
}

void McLeodStudy::FrontPassesTheShorelineAndAdvances() {
    for (const char* model : {"model_1", "model_2"}) {
        const Csv front = ReadCsv(*dir / model / "front.csv");
        ASSERT_GE(front.rows.size(), 20u);
        double previous = -1e9, largestRetreat = 0;
        for (std::size_t r = 0; r < front.rows.size(); ++r) {
            if (front.rows[r][2].empty()) continue;  // no current at that time
            const double x = front.Value(r, "x_front");
            EXPECT_GE(front.Value(r, "t_f"), 0.0);
            largestRetreat = std::max(largestRetreat, previous - x);
            previous = std::max(previous, x);
        }
        const double advance =
            front.Value(front.rows.size() - 1, "x_front") - front.Value(0, "x_front");
        std::printf("%s: front advanced %.3f m in %.2f s; largest step back %.4f m\n", model,
                    advance, front.Value(front.rows.size() - 1, "t_f"), largestRetreat);
        EXPECT_GT(advance, 2 * D0) << model;
        // Monotonic to the probe's resolution: it reports the leading particle, and when that
        // one drops out (its averaged C below the threshold, or it leaves the near-bed band)
        // the next one takes over, a lattice neighbour up to a diagonal sqrt(2) d0 behind.
        EXPECT_LE(largestRetreat, std::sqrt(2.0) * D0) << model;
    }
}

void McLeodStudy::DepositIsNonNegativeAndIntegratesToTheDepositedVolume() {
    for (const char* model : {"model_1", "model_2"}) {
        const Csv deposit = ReadCsv(*dir / model / "deposit.csv");
        const Csv diag = ReadCsv(*dir / model / "diagnostics.csv");
        ASSERT_EQ(deposit.header, (std::vector<std::string>{"time", "x", "y", "mass_per_area"}));
        const std::string lastTime = deposit.rows.back()[0];
        double integral = 0, previousX = -1e9;
        for (const auto& row : deposit.rows) {
            EXPECT_GE(Number(row[3]), 0.0);
            if (row[0] != lastTime) continue;
            EXPECT_GT(Number(row[1]), previousX);  // one row per 5 cm bin, in x order
            previousX = Number(row[1]);
            integral += Number(row[3]) * 0.05 / 3220.0;  // bin width 5 cm, m^3/m
        }
        const double deposited = diag.Value(diag.rows.size() - 1, "deposited_volume");
        EXPECT_EQ(Number(lastTime), diag.Value(diag.rows.size() - 1, "time"));
        EXPECT_GT(deposited, 0);
        EXPECT_NEAR(integral, deposited, 1e-9 * deposited) << model;
    }
}

void McLeodStudy::ReportHasTheFiguresAndNumbers() {
    const fs::path report = *dir / "report";
    const std::string cmd = std::string(NIGORI_BINARY_DIR) + "/bin/nigori report " +
                            (*dir / "model_1").string() + " " + (*dir / "model_2").string() +
                            " -o " + report.string() + " > " + (*dir / "report.log").string() +
                            " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << ReadFile(*dir / "report.log");
    for (const char* f : {"front.png", "deposit.png", "suspension.png", "panels_model_1.png",
                          "panels_model_2.png"}) {
        const std::string png = ReadFile(report / f);
        ASSERT_GT(png.size(), 1000u) << f;
        EXPECT_EQ(png.substr(1, 3), "PNG") << f;
    }
    const std::string md = ReadFile(report / "report.md");
    EXPECT_TRUE(Contains(md, "x_front at t_f = 5 s")) << md;
    EXPECT_TRUE(Contains(md, "| model_1 | model_1 |")) << md;
    EXPECT_TRUE(Contains(md, "| model_2 | model_2 |")) << md;
    EXPECT_TRUE(Contains(md, "peak deposit")) << md;
    EXPECT_TRUE(Contains(md, "in suspension at t_f = 5 s")) << md;
    EXPECT_TRUE(Contains(md, "`sediment.model` | `model_1` | `model_2`")) << md;
    EXPECT_TRUE(Contains(md, "2.90235")) << md;  // the released mass in the budget table
    // Issue 15 item 14: a run named after its model is not "model_1 (model_1)"; the resolved
    // settings are compared (no key shows as None); no absolute path of this machine.
    EXPECT_FALSE(Contains(md, "model_1 (model_1)")) << md;
    EXPECT_FALSE(Contains(md, "`None`")) << md;
    EXPECT_FALSE(Contains(md, fs::absolute(dir->path).string())) << md;
    EXPECT_TRUE(Contains(md, "`../shoreline/checkpoints/checkpoint_")) << md;
}

TEST_F(McLeodStudy, CoarseStudy) {
    {
        SCOPED_TRACE("ParentStopsWhenTheFrontReachesTheShoreline");
        ParentStopsWhenTheFrontReachesTheShoreline();
    }
    {
        SCOPED_TRACE("BranchesStartFromTheSharedState");
        BranchesStartFromTheSharedState();
    }
    {
        SCOPED_TRACE("SedimentBudgetIsTheReleasedMass");
        SedimentBudgetIsTheReleasedMass();
    }
    {
        SCOPED_TRACE("FrontPassesTheShorelineAndAdvances");
        FrontPassesTheShorelineAndAdvances();
    }
    {
        SCOPED_TRACE("DepositIsNonNegativeAndIntegratesToTheDepositedVolume");
        DepositIsNonNegativeAndIntegratesToTheDepositedVolume();
    }
    {
        SCOPED_TRACE("ReportHasTheFiguresAndNumbers");
        ReportHasTheFiguresAndNumbers();
    }
}

/// Deletes the lines of a TOML file that set key (a key a run written before it existed lacks).
void DropKey(const fs::path& toml, const std::string& key) {
    std::stringstream in(ReadFile(toml));
    std::string kept;
    for (std::string line; std::getline(in, line);)
        if (line.rfind(key + " =", 0) != 0) kept += line + "\n";
    replaytest::WriteFile(toml, kept);
}

TEST(Report, ComparesResolvedSettingsWithPathsRelativeToIt) {
    // Issue 15 item 14, on two small runs: model_1 (a run made before scheme.ds_zone existed:
    // the key is gone from its case.resolved.toml) and model_2 branched from its checkpoint.
    replaytest::TempDir dir;
    const fs::path casePath = dir / "dam.toml";
    replaytest::WriteFile(casePath, replaytest::SmallDamBreakToml());
    const fs::path m1 = dir / "model_1", m2 = dir / "model_2", report = dir / "report";
    replaytest::Command c =
        replaytest::RunNigori({"run", casePath.string(), "-o", m1.string(), "--until", "0.05",
                               "--set", "sediment.model=model_1", "-q"},
                              dir / "log");
    ASSERT_EQ(c.exitCode, 0) << c.output;
    std::string checkpoint;
    for (const auto& e : fs::directory_iterator(m1 / "checkpoints"))
        checkpoint = std::max(checkpoint, e.path().string());
    c = replaytest::RunNigori({"branch", checkpoint, "-o", m2.string(), "--until", "0.075", "--set",
                               "sediment.model=model_2", "-q"},
                              dir / "log");
    ASSERT_EQ(c.exitCode, 0) << c.output;
    const std::string resolved = ReadFile(m1 / "case.resolved.toml");
    ASSERT_TRUE(Contains(resolved, "ds_zone = ")) << resolved;
    DropKey(m1 / "case.resolved.toml", "ds_zone");
    ASSERT_FALSE(Contains(ReadFile(m1 / "case.resolved.toml"), "ds_zone = "));

    c = replaytest::RunNigori({"report", m1.string(), m2.string(), "-o", report.string()},
                              dir / "log");
    ASSERT_EQ(c.exitCode, 0) << c.output;
    const std::string md = ReadFile(report / "report.md");
    // The one setting that differs; ds_zone is the default in both.
    EXPECT_TRUE(Contains(md, "| `sediment.model` | `model_1` | `model_2` |")) << md;
    EXPECT_FALSE(Contains(md, "ds_zone")) << md;
    EXPECT_FALSE(Contains(md, "`None`")) << md;
    // Named once where the directory is named after the model.
    EXPECT_FALSE(Contains(md, "model_1 (model_1)")) << md;
    EXPECT_FALSE(Contains(md, "model_2 (model_2)")) << md;
    // Paths relative to the report: the runs and model_2's parent checkpoint.
    EXPECT_FALSE(Contains(md, dir.path.string())) << md;
    EXPECT_TRUE(Contains(md, "`../model_1`, `../model_2`")) << md;
    EXPECT_TRUE(
        Contains(md, "`../model_1/checkpoints/" + fs::path(checkpoint).filename().string() + "`"))
        << md;
    // The resolved copies it compared are not left in the report directory.
    for (const auto& e : fs::directory_iterator(report))
        EXPECT_FALSE(Contains(e.path().filename().string(), "resolved")) << e.path();
}

TEST(Report, HeadLostWhereTheFrontVanishes) {
    // A current whose last turbid particle near the bed settles out beyond the toe leaves no
    // front at all rather than one that falls back upslope: its head is lost where the front
    // vanishes (a slope of 30 degrees in the McLeod geometry did that at t_f = 8.1 s, and the
    // report said "—", as for a head never lost).
    replaytest::TempDir dir;
    const fs::path casePath = dir / "dam.toml";
    replaytest::WriteFile(casePath, replaytest::SmallDamBreakToml());
    const fs::path run = dir / "model_1", report = dir / "report";
    replaytest::Command c =
        replaytest::RunNigori({"run", casePath.string(), "-o", run.string(), "--until", "0.02",
                               "--set", "sediment.model=model_1", "-q"},
                              dir / "log");
    ASSERT_EQ(c.exitCode, 0) << c.output;
    replaytest::WriteFile(run / "front.csv",
                          "time,t_f,x_front\n0,0,0\n0.5,0.5,0.3\n1,1,0.6\n1.5,1.5,\n2,2,\n");
    c = replaytest::RunNigori({"report", run.string(), "-o", report.string()}, dir / "log");
    ASSERT_EQ(c.exitCode, 0) << c.output;
    const std::string md = ReadFile(report / "report.md");
    EXPECT_TRUE(Contains(md, "| 1.5 (no front left) |")) << md;
}

}  // namespace
}  // namespace nigori

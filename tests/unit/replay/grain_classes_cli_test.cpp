// Grain-size classes through the commands (issue 16): a two-class run writes the class columns,
// fields and deposit d50; a branch refuses other classes and accepts another hindered law; the
// report plots the deposit per class and its d50; render draws a class's concentration.
#include <gtest/gtest.h>

#include <string>

#include "replay_test_support.h"
#include "tests/support/fit.h"

namespace nigori {
namespace {

namespace fs = std::filesystem;
using replaytest::Contains;
using replaytest::ReadFile;
using replaytest::RunNigori;

TEST(GrainClassesCli, RunBranchReportAndRenderWithTwoClasses) {
    replaytest::TempDir dir;
    const fs::path run = dir / "run", branch = dir / "branch", report = dir / "report";
    replaytest::Command c =
        RunNigori({"run", testing::CasePath("settling_column_two_classes.toml"), "-o", run.string(),
                   "--until", "1.5", "--set", "output.field_every=0.5", "--set",
                   "output.checkpoint_every=0.5", "-q"},
                  dir / "log");
    ASSERT_EQ(c.exitCode, 0) << c.output;
    const std::string diagnostics = ReadFile(run / "diagnostics.csv");
    EXPECT_TRUE(Contains(diagnostics.substr(0, diagnostics.find('\n')),
                         ",suspended_volume_fine,deposited_volume_fine,suspended_volume_coarse,"
                         "deposited_volume_coarse"))
        << diagnostics.substr(0, 400);
    const std::string deposit = ReadFile(run / "deposit.csv");
    EXPECT_EQ(deposit.substr(0, deposit.find('\n')),
              "time,x,y,mass_per_area,mass_per_area_fine,mass_per_area_coarse,d50");

    std::string checkpoint;
    for (const auto& e : fs::directory_iterator(run / "checkpoints"))
        checkpoint = std::max(checkpoint, e.path().string());
    // The classes describe the state: a branch may not change them, and creates nothing.
    for (const std::string set : {"sediment.class.0.d=9e-5", "sediment.class.1.name=big"}) {
        c = RunNigori({"branch", checkpoint, "-o", branch.string(), "--set", set, "-q"},
                      dir / "log");
        EXPECT_NE(c.exitCode, 0) << set;
        EXPECT_TRUE(Contains(c.output, "sediment.class[")) << c.output;
        EXPECT_FALSE(fs::exists(branch)) << set;
    }
    // ... but the settling law may change.
    c = RunNigori({"branch", checkpoint, "-o", branch.string(), "--until", "1.6", "--set",
                   "sediment.hindered_law=richardson_zaki", "-q"},
                  dir / "log");
    ASSERT_EQ(c.exitCode, 0) << c.output;

    c = RunNigori({"report", run.string(), branch.string(), "-o", report.string()}, dir / "log");
    ASSERT_EQ(c.exitCode, 0) << c.output;
    for (const char* f : {"deposit_classes.png", "d50.png"})
        EXPECT_EQ(ReadFile(report / f).substr(1, 3), "PNG") << f;
    const std::string md = ReadFile(report / "report.md");
    EXPECT_TRUE(Contains(md, "## Grain sizes")) << md;
    EXPECT_TRUE(Contains(md, "| run | fine |")) << md;
    EXPECT_TRUE(Contains(md, "| run | coarse |")) << md;

    c = RunNigori({"render", run.string(), "--field", "deposit_coarse", "--times", "1.5", "-o",
                   (dir / "coarse.png").string(), "-q"},
                  dir / "log");
    ASSERT_EQ(c.exitCode, 0) << c.output;
    c = RunNigori({"render", run.string(), "--field", "concentration_medium", "--times", "1", "-o",
                   (dir / "none.png").string(), "-q"},
                  dir / "log");
    EXPECT_NE(c.exitCode, 0);
    EXPECT_TRUE(Contains(c.output, "its grain-size classes are: fine, coarse")) << c.output;
}

}  // namespace
}  // namespace nigori

// Arguments of the run commands that must be refused before anything is written.
#include <gtest/gtest.h>

#include "replay_test_support.h"

namespace nigori {
namespace {

using replaytest::Contains;
using replaytest::TempDir;
using replaytest::WriteFile;
namespace fs = std::filesystem;

TEST(CliArgs, UntilMustBeAFiniteTime) {
    TempDir dir;
    const fs::path casePath = dir / "dam.toml";
    WriteFile(casePath, replaytest::SmallDamBreakToml());
    for (const std::string bad : {"nan", "inf", "-1", "0.1s", "x"}) {
        const fs::path out = dir / ("out_" + std::to_string(bad.size()) + bad.substr(0, 1));
        const replaytest::Command c = replaytest::RunNigori(
            {"run", casePath.string(), "-o", out.string(), "--until", bad, "-q"}, dir / "log");
        EXPECT_NE(c.exitCode, 0) << bad;
        EXPECT_TRUE(Contains(c.output, "--until")) << c.output;
        EXPECT_FALSE(fs::exists(out)) << bad;  // refused before OUT is made
    }
    const replaytest::Command branch = replaytest::RunNigori(
        {"branch", (dir / "none.ckpt").string(), "-o", (dir / "b").string(), "--until", "nan"},
        dir / "log");
    EXPECT_NE(branch.exitCode, 0);
    EXPECT_TRUE(Contains(branch.output, "finite time")) << branch.output;
    const replaytest::Command resume =
        replaytest::RunNigori({"resume", dir.path.string(), "--until", "nan"}, dir / "log");
    EXPECT_NE(resume.exitCode, 0);
    EXPECT_TRUE(Contains(resume.output, "finite time")) << resume.output;
}

}  // namespace
}  // namespace nigori

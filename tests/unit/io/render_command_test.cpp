// Frames from runs: the field reader, `nigori render` on a short run (PNG frames, a 10-frame
// movie checked with ffprobe, panels, errors) and in-run frames (output.frame_every). DISPLAY
// is unset for the whole binary.
#include "run/render_command.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <limits>

#include "case/case_loader.h"
#include "io/field_reader.h"
#include "io/field_writer.h"
#include "render/png_io.h"
#include "run/render_source.h"
#include "run/run.h"
#include "tests/unit/render/render_test_support.h"

namespace nigori {
namespace {

namespace fs = std::filesystem;
using render::testing::TempDir;

const ::testing::Environment* const noDisplay =
    ::testing::AddGlobalTestEnvironment(new render::testing::NoDisplay);

/// A coarse dam break (about 200 fluid particles) that runs in a second or two.
const std::string TinyDamBreak = R"(schema_version = 1
name = "tiny_dam"
[particles]
spacing = 0.0146
[time]
end = 0.09
[output]
field_every = 0.01
diagnostics_every = 0.01
[[fluid]]
box = [0.0, 0.0, 0.146, 0.292]
[[wall]]
points = [[0.0, 0.584], [0.0, 0.0], [0.584, 0.0], [0.584, 0.584]]
)";

/// Runs the tiny dam break into dir with extra overrides; returns the exit status.
int RunTiny(const fs::path& dir, const std::vector<std::string>& overrides = {}) {
    const Case c = LoadCaseString(TinyDamBreak, "tiny_dam.toml", overrides);
    RunOptions opt;
    opt.outDir = dir.string();
    opt.quiet = true;
    opt.threads = 1;
    return RunCase(c, opt);
}

RenderCommandOptions Options(const fs::path& src) {
    RenderCommandOptions o;
    o.source = src.string();
    o.frame.field = "velocity";
    o.frame.width = 320;
    o.frame.height = 240;
    o.quiet = true;
    return o;
}

/// One shared run for the tests that only read it.
class RenderFromRun : public ::testing::Test {
  protected:
    static void SetUpTestSuite() {
        run = new TempDir("RenderFromRun");
        ASSERT_EQ(RunTiny(run->path / "run"), 0);
    }
    static void TearDownTestSuite() {
        delete run;
        run = nullptr;
    }
    static fs::path Run() { return run->path / "run"; }
    static TempDir* run;
};
TempDir* RenderFromRun::run = nullptr;

TEST_F(RenderFromRun, FieldFilesReadBackAsWritten) {
    const std::vector<FieldFileInfo> files = ListFieldFiles((Run() / "fields").string());
    ASSERT_EQ(files.size(), 10u);
    EXPECT_NEAR(files.back().time, 0.09, 1e-9);
    const ParticleArrays p = ReadFieldFile(files.back().path);
    // Write what was read and read that again: the same bits.
    TempDir dir;
    FieldWriter writer(dir.path.string());
    ParticleArrays copy = p;
    writer.Write(copy, files.back().time, files.back().step);
    ParticleArrays again =
        ReadFieldFile((dir.path / FieldWriter::FileName(files.back().step)).string());
    EXPECT_EQ(again.x, p.x);
    EXPECT_EQ(again.u, p.u);
    EXPECT_EQ(again.p, p.p);
    EXPECT_EQ(again.type, p.type);
    EXPECT_EQ(again.id, p.id);
    EXPECT_EQ(again.normal, p.normal);
    EXPECT_GT(p.Size(), 200u);
    // Only some fields: the others keep their defaults.
    const ParticleArrays some = ReadFieldFile(files.back().path, {"velocity"});
    EXPECT_EQ(some.u, p.u);
    EXPECT_EQ(some.type, p.type);
    EXPECT_EQ(some.p, std::vector<Real>(p.Size(), 0));
}

// A second, shorter render into the same directory leaves no frames of the first behind
// (ffmpeg would read them as the continuation), and a non-finite --every or --fps is refused.
TEST_F(RenderFromRun, ARenderIntoADirectoryRemovesTheFramesOfALongerOne) {
    TempDir dir;
    RenderCommandOptions o = Options(Run());
    o.frame.width = 64;
    o.frame.height = 48;
    o.out = (dir.path / "frames").string();
    ASSERT_EQ(RenderCommand(o), 0);
    const auto count = [&] {
        return std::distance(fs::directory_iterator(o.out), fs::directory_iterator{});
    };
    EXPECT_EQ(count(), 10);
    std::ofstream(dir.path / "frames" / "notes.txt") << "mine";
    o.every = 0.05;
    ASSERT_EQ(RenderCommand(o), 0);
    EXPECT_EQ(count(), 3);  // frames 0 and 1 (t = 0 and 0.05), and the user's file
    EXPECT_TRUE(fs::exists(dir.path / "frames" / "notes.txt"));
    EXPECT_FALSE(fs::exists(dir.path / "frames" / "frame_00002.png"));
    o.every = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(RenderCommand(o), 1);
    o.every = 0;
    o.fps = std::numeric_limits<double>::infinity();
    EXPECT_EQ(RenderCommand(o), 1);
}

// A --view that holds no particle draws an empty frame: the command says so (it exited 0
// without a word).
TEST_F(RenderFromRun, AViewWithoutParticlesIsWarned) {
    TempDir dir;
    RenderCommandOptions o = Options(Run());
    o.frame.width = 64;
    o.frame.height = 48;
    o.times = {0.05};
    o.out = (dir.path / "empty.png").string();
    o.frame.view = render::ViewBox{5, 6, 5, 6};
    ::testing::internal::CaptureStderr();
    EXPECT_EQ(RenderCommand(o), 0);
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("no particle of t = 0.05 s lies in --view 5,6,5,6"), std::string::npos)
        << err;
    o.frame.view = render::ViewBox{0, 0.3, 0, 0.3};
    ::testing::internal::CaptureStderr();
    EXPECT_EQ(RenderCommand(o), 0);
    EXPECT_EQ(::testing::internal::GetCapturedStderr().find("no particle"), std::string::npos);
}

TEST_F(RenderFromRun, SourceKnowsTheCaseSpacing) {
    const RenderSource s = OpenRenderSource(Run().string());
    EXPECT_EQ(s.snapshots.size(), 10u);
    EXPECT_DOUBLE_EQ(s.spacing, 0.0146);
    EXPECT_DOUBLE_EQ(s.smoothingRatio, 1.2);
    const RenderSource one = OpenRenderSource(s.snapshots[3].path);
    ASSERT_EQ(one.snapshots.size(), 1u);
    EXPECT_DOUBLE_EQ(one.spacing, 0.0146);
}

TEST_F(RenderFromRun, MovieOfTenFramesHasTenFramesOfTheRightSize) {
    TempDir out;
    RenderCommandOptions o = Options(Run());
    o.movie = (out.path / "dam.mp4").string();
    o.out = (out.path / "png").string();
    ASSERT_EQ(RenderCommand(o), 0);
    EXPECT_EQ(render::testing::Probe(out.path / "dam.mp4"), "h264,320,240,10");
    for (int k = 0; k < 10; ++k) {
        const render::Image img =
            render::ReadPng((out.path / "png" / fmt::format("frame_{:05d}.png", k)).string());
        EXPECT_EQ(img.width, 320);
        EXPECT_EQ(img.height, 240);
    }
}

TEST_F(RenderFromRun, OddSizesBecomeEvenInMovies) {
    TempDir out;
    RenderCommandOptions o = Options(Run());
    o.frame.width = 321;
    o.frame.height = 181;
    o.every = 0.03;
    o.movie = (out.path / "odd.mp4").string();
    ASSERT_EQ(RenderCommand(o), 0);
    EXPECT_EQ(render::testing::Probe(out.path / "odd.mp4"),
              "h264,322,182,4");  // t = 0, 0.03, 0.06, 0.09
}

TEST_F(RenderFromRun, OneTimeAndPanelsAsPngFiles) {
    TempDir out;
    RenderCommandOptions o = Options(Run());
    o.times = {0.05};
    o.out = (out.path / "one.png").string();
    ASSERT_EQ(RenderCommand(o), 0);
    EXPECT_EQ(render::ReadPng(o.out).width, 320);

    RenderCommandOptions panels = Options(Run());
    panels.panels = {0.0, 0.04, 0.08};
    panels.frame.width = 400;
    panels.out = (out.path / "fig").string();
    ASSERT_EQ(RenderCommand(panels), 0);
    const render::Image fig = render::ReadPng((out.path / "fig" / "panels.png").string());
    EXPECT_EQ(fig.width, 400);
    EXPECT_GT(fig.height, 3 * 200);  // the tank is square: three panels stacked
}

TEST_F(RenderFromRun, ErrorsSayWhatIsWrong) {
    TempDir out;
    RenderCommandOptions o = Options(Run());
    o.out = (out.path / "x.png").string();  // one file, ten frames
    EXPECT_EQ(RenderCommand(o), 1);
    o.times = {0.05};
    o.frame.field = "salinity";
    ::testing::internal::CaptureStderr();
    EXPECT_EQ(RenderCommand(o), 1);
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find("unknown field 'salinity'"), std::string::npos) << err;
    EXPECT_NE(err.find("concentration"), std::string::npos) << err;

    EXPECT_THROW(ParseView("0,1,2"), std::invalid_argument);
    EXPECT_THROW(ParseView("1,0,0,1"), std::invalid_argument);
    try {
        ParseRange("0.2,0.1");
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("LO,HI"), std::string::npos);
    }
    int w = 0, h = 0;
    EXPECT_THROW(ParseSize("1600*600", w, h), std::invalid_argument);
    ParseSize("1600x600", w, h);
    EXPECT_EQ(w, 1600);
    EXPECT_EQ(h, 600);
}

// The time labels: enough decimals to tell the times apart and to write each as it is (the
// panels 0.25, 1.25 and 2.75 were labelled 0.2, 1.2 and 2.8 with the gap's one decimal).
TEST(RenderCommand, TimeLabelsWriteEachTimeAsItIs) {
    EXPECT_EQ(TimeDecimals({0.25, 1.25, 2.75}), 2);
    EXPECT_EQ(TimeDecimals({1.0, 2.0, 3.0}), 1);
    EXPECT_EQ(TimeDecimals({0.1, 0.2, 0.30000000000000004}), 1);  // the clock's 3 * 0.1
    EXPECT_EQ(TimeDecimals({0.5, 0.505}), 3);
    EXPECT_EQ(TimeDecimals({0.25}), 2);
    EXPECT_EQ(TimeDecimals({1.4884615384615}), 6);
}

TEST(RenderSource, CheckpointsAreRendered) {
    TempDir dir;
    // A turbid run: its checkpoints carry concentration and deposits.
    ASSERT_EQ(RunTiny(dir.path / "run", {"fluid.0.concentration=0.1", "sediment.model=model_1",
                                         "output.checkpoint_every=0.02"}),
              0);
    const RenderSource src = OpenRenderSource((dir.path / "run" / "checkpoints").string());
    ASSERT_GE(src.snapshots.size(), 2u);
    EXPECT_GT(src.spacing, 0);
    const SnapshotRef& last = src.snapshots.back();
    EXPECT_EQ(last.kind, SnapshotKind::Checkpoint);
    // The final checkpoint and the final field file hold the same concentration and deposit.
    const ParticleArrays fromCkpt = LoadSnapshot(last);
    const RenderSource fields = OpenRenderSource((dir.path / "run").string());
    const ParticleArrays fromFields = LoadSnapshot(fields.snapshots.back());
    EXPECT_EQ(fields.snapshots.back().step, last.step);
    ASSERT_EQ(fromCkpt.Size(), fromFields.Size());
    EXPECT_EQ(fromCkpt.c, fromFields.c);
    EXPECT_EQ(fromCkpt.deposit, fromFields.deposit);
    // One checkpoint file renders to a PNG of the asked size.
    RenderCommandOptions o = Options(last.path);
    o.frame.field = "concentration";
    o.out = (dir.path / "frames").string();
    ASSERT_EQ(RenderCommand(o), 0);
    const render::Image img = render::ReadPng((dir.path / "frames" / "frame_00000.png").string());
    EXPECT_EQ(img.width, 320);
    EXPECT_EQ(img.height, 240);
    // A damaged checkpoint is refused by name.
    const fs::path bad = dir.path / "bad.ckpt";
    std::ofstream(bad) << "x";
    try {
        OpenRenderSource(bad.string());
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("bad.ckpt"), std::string::npos) << e.what();
    }
}

TEST(RunFrames, FramesAtMultiplesOfFrameEvery) {
    TempDir dir;
    ASSERT_EQ(RunTiny(dir.path, {"output.frame_every=0.02", "output.frame_field=velocity",
                                 "output.frame_size=400x300"}),
              0);
    for (int k = 0; k <= 4; ++k) {
        const fs::path png = dir.path / "frames" / fmt::format("frame_{:05d}.png", k);
        ASSERT_TRUE(fs::exists(png)) << png;
        const render::Image img = render::ReadPng(png.string());
        EXPECT_EQ(img.width, 400);
        EXPECT_EQ(img.height, 300);
    }
    EXPECT_FALSE(fs::exists(dir.path / "frames" / "frame_00005.png"));
}

TEST(RunFrames, AResumedRunKeepsTheFrameOfItsStartingTime) {
    // The frame at the checkpoint a run resumes from was deleted as stale and never drawn
    // again (the resumed run does not draw its starting state).
    TempDir dir;
    const std::vector<std::string> frames = {"output.frame_every=0.02", "output.frame_size=320x240",
                                             "output.checkpoint_every=0.04"};
    RunOptions opt;
    opt.outDir = (dir.path / "run").string();
    opt.quiet = true;
    opt.threads = 1;
    opt.until = 0.04;
    ASSERT_EQ(RunCase(LoadCaseString(TinyDamBreak, "tiny_dam.toml", frames), opt), 0);
    const fs::path start = dir.path / "run" / "frames" / "frame_00002.png";
    ASSERT_TRUE(fs::exists(start));
    const auto written = fs::last_write_time(start);
    // A stale frame after the checkpoint (of a run killed later) is replaced.
    const fs::path stale = dir.path / "run" / "frames" / "frame_00003.png";
    std::ofstream(stale) << "stale";
    opt.until = 0.08;
    ASSERT_EQ(ResumeRun(opt.outDir, opt), 0);
    ASSERT_TRUE(fs::exists(start));
    EXPECT_EQ(fs::last_write_time(start), written);
    for (int k = 3; k <= 4; ++k) {
        const fs::path png = dir.path / "run" / "frames" / fmt::format("frame_{:05d}.png", k);
        ASSERT_TRUE(fs::exists(png)) << png;
        EXPECT_EQ(render::ReadPng(png.string()).width, 320) << png;
    }
}

TEST(RunFrames, FrameKeysAreValidated) {
    EXPECT_THROW(LoadCaseString(TinyDamBreak, "t.toml", {"output.frame_size=1600"}),
                 std::exception);
    EXPECT_THROW(LoadCaseString(TinyDamBreak, "t.toml", {"output.frame_field=salinity"}),
                 std::exception);
    EXPECT_THROW(LoadCaseString(TinyDamBreak, "t.toml", {"output.frame_range=[1.0, 0.0]"}),
                 std::exception);
    const Case c = LoadCaseString(TinyDamBreak, "t.toml", {"output.frame_size=640x480"});
    EXPECT_EQ(c.output.frameWidth, 640);
    EXPECT_EQ(c.output.frameHeight, 480);
    EXPECT_EQ(c.output.frameField, "concentration");
    EXPECT_EQ(c.output.frameEvery, 0);
}

}  // namespace
}  // namespace nigori

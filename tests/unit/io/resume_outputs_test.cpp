// What a resumed run does to the outputs it continues: diagnostics.csv truncated to the
// checkpoint's time and appended to; field snapshots after the checkpoint's step dropped.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/diagnostics_writer.h"
#include "io/field_writer.h"
#include "run/run_directory.h"

namespace nigori {
namespace {

namespace fs = std::filesystem;

class TempDir {
  public:
    TempDir() {
        const auto* info = testing::UnitTest::GetInstance()->current_test_info();
        path = fs::temp_directory_path() / (std::string("nigori_io_") + info->test_suite_name() +
                                            "_" + info->name() + "_" + std::to_string(getpid()));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    fs::path path;
};

std::string Read(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

Diagnostics Row(double t, std::int64_t step) {
    Diagnostics d;
    d.time = static_cast<Real>(t);
    d.step = step;
    d.probes = {{"front_x", Real(0.1) * static_cast<Real>(step)}};
    return d;
}

TEST(ResumeOutputs, DiagnosticsKeepRowsUpToTheCheckpointAndAppend) {
    TempDir dir;
    const std::string path = (dir.path / "diagnostics.csv").string();
    std::string expected;
    {
        DiagnosticsWriter w(path);
        for (int k = 0; k <= 6; ++k) {
            w.Write(Row(0.01 * k, 10 * k));
            if (k == 3) expected = Read(path);
        }
    }
    // A partial line, as after a power cut.
    std::ofstream(path, std::ios::app) << "0.07,70,0.001";
    EXPECT_EQ(DiagnosticsWriter::KeepRowsUpTo(path, 0.03), 4u);  // t = 0, 0.01, 0.02, 0.03
    EXPECT_EQ(Read(path), expected);
    {
        DiagnosticsWriter w(path, DiagnosticsWriter::Mode::Append);
        w.Write(Row(0.04, 40));
        Diagnostics other = Row(0.05, 50);
        other.probes[0].first = "p_wall";
        EXPECT_THROW(w.Write(other), std::runtime_error);  // columns come from the header
    }
    EXPECT_EQ(Read(path), expected + DiagnosticsWriter::Row(Row(0.04, 40)) + "\n");
    EXPECT_EQ(DiagnosticsWriter::KeepRowsUpTo((dir.path / "missing.csv").string(), 1.0), 0u);
    EXPECT_FALSE(fs::exists(dir.path / "missing.csv"));
}

TEST(ResumeOutputs, FieldWriterDropsSnapshotsAfterTheCheckpoint) {
    TempDir dir;
    ParticleArrays p;
    for (int i = 0; i < 4; ++i) p.Add(Vec2(i, 0), ParticleType::Fluid, 1000, 0);
    const std::string fields = (dir.path / "fields").string();
    {
        FieldWriter w(fields);
        for (int s : {0, 10, 20, 30}) w.Write(p, 0.001 * s, s);
    }
    FieldWriter resumed(fields);
    ASSERT_EQ(resumed.Grids().size(), 4u);
    EXPECT_EQ(resumed.DropAfter(15), 2);
    ASSERT_EQ(resumed.Grids().size(), 2u);
    EXPECT_EQ(resumed.Grids().back().step, 10);
    EXPECT_FALSE(fs::exists(fs::path(fields) / FieldWriter::FileName(20)));
    EXPECT_TRUE(fs::exists(fs::path(fields) / FieldWriter::FileName(10)));
    EXPECT_EQ(Read(resumed.XdmfPath()), FieldWriter::XdmfDocument(resumed.Grids()));
}

TEST(ResumeOutputs, CheckpointFilesSortByStepAndArePruned) {
    TempDir dir;
    const fs::path ck = dir.path / "checkpoints";
    fs::create_directories(ck);
    for (const std::int64_t s :
         {std::int64_t(120), std::int64_t(5), std::int64_t(40000000000), std::int64_t(77)}) {
        std::ofstream(ck / CheckpointFileName(s)) << "x";
    }
    std::ofstream(ck / "checkpoint_0000000001.ckpt.tmp") << "x";
    std::ofstream(ck / "checkpoint_0000000002.ckpt.damaged") << "x";
    EXPECT_EQ(CheckpointFileName(42), "checkpoint_0000000042.ckpt");
    auto files = ListCheckpoints(ck.string());
    ASSERT_EQ(files.size(), 4u);
    EXPECT_EQ(files[0].step, 5);
    EXPECT_EQ(files[3].step, 40000000000);
    EXPECT_EQ(PruneCheckpoints(ck.string(), 2), 2);
    files = ListCheckpoints(ck.string());
    ASSERT_EQ(files.size(), 2u);
    EXPECT_EQ(files[0].step, 120);
    EXPECT_EQ(PruneCheckpoints(ck.string(), 0), 0);
    EXPECT_EQ(RunDirectoryOf((ck / "x.ckpt").string()), dir.path.string());
    EXPECT_EQ(RunDirectoryOf("elsewhere/x.ckpt"), "");
}

}  // namespace
}  // namespace nigori

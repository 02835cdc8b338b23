// DiagnosticsWriter: header from the first row, values that read back to the same bits.
#include "io/diagnostics_writer.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "tests/support/file_size_limit.h"

namespace nigori {
namespace {

namespace fs = std::filesystem;

fs::path TempFile(const std::string& name) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    return fs::temp_directory_path() /
           (std::string("nigori_io_") + info->name() + "_" + std::to_string(getpid()) + "_" + name);
}

std::vector<std::string> ReadLines(const fs::path& path) {
    std::ifstream in(path);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
}

std::vector<std::string> Split(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) out.push_back(cell);
    return out;
}

Diagnostics MakeRow(Real time, std::int64_t step) {
    Diagnostics d;
    d.time = time;
    d.step = step;
    d.dt = Real(1) / 3 * Real(1e-4);
    d.nFluid = 1234;
    d.ppeIterations = 57;
    d.ppeResidual = Real(9.87654321e-9);
    d.maxDensityError = Real(0.1) + Real(0.2);
    d.kineticEnergy = Real(1e-300) * (step + 1);
    d.fluidVolume = Real(2) / 7;
    d.suspendedVolume = Real(1) / 11;
    d.depositedVolume = Real(3e-7) + time;
    d.sedimentMassError = Real(-2.5e-16);
    d.sedimentMass = Real(2.9000000000000004);
    d.sedimentMassInitial = Real(2.9);
    d.probes = {{"front", Real(0.6) + time}, {"p_gauge_1", Real(-1) / 9}};
    return d;
}

void ExpectSameBits(Real expected, const std::string& text) {
    char* end = nullptr;
    const double parsed = std::strtod(text.c_str(), &end);
    EXPECT_EQ(*end, '\0') << text;
    const Real value = static_cast<Real>(parsed);
    EXPECT_EQ(std::memcmp(&value, &expected, sizeof value), 0)
        << text << " does not read back to the written value";
}

TEST(DiagnosticsWriter, HeaderAndRowsRoundTrip) {
    const fs::path path = TempFile("diagnostics.csv");
    const Diagnostics rows[] = {MakeRow(0, 0), MakeRow(Real(0.01), 17), MakeRow(Real(1) / 3, 40)};
    {
        DiagnosticsWriter writer(path.string());
        EXPECT_EQ(writer.Path(), path.string());
        for (const auto& d : rows) {
            writer.Write(d);
            // Flushed after every row: the file is complete while the writer is open.
            EXPECT_EQ(ReadLines(path).size(), static_cast<std::size_t>(&d - rows) + 2);
        }
    }
    const auto lines = ReadLines(path);
    ASSERT_EQ(lines.size(), 4u);
    EXPECT_EQ(lines[0],
              "time,step,dt,n_fluid,ppe_iterations,ppe_residual,max_density_error,"
              "kinetic_energy,fluid_volume,suspended_volume,deposited_volume,"
              "sediment_mass_error,sediment_mass,sediment_mass_initial,front,p_gauge_1");
    for (int r = 0; r < 3; ++r) {
        const Diagnostics& d = rows[r];
        const auto cells = Split(lines[static_cast<std::size_t>(r) + 1]);
        ASSERT_EQ(cells.size(), 16u);
        ExpectSameBits(d.time, cells[0]);
        EXPECT_EQ(cells[1], std::to_string(d.step));
        ExpectSameBits(d.dt, cells[2]);
        EXPECT_EQ(cells[3], "1234");
        EXPECT_EQ(cells[4], "57");
        ExpectSameBits(d.ppeResidual, cells[5]);
        ExpectSameBits(d.maxDensityError, cells[6]);
        ExpectSameBits(d.kineticEnergy, cells[7]);
        ExpectSameBits(d.fluidVolume, cells[8]);
        ExpectSameBits(d.suspendedVolume, cells[9]);
        ExpectSameBits(d.depositedVolume, cells[10]);
        ExpectSameBits(d.sedimentMassError, cells[11]);
        ExpectSameBits(d.sedimentMass, cells[12]);
        ExpectSameBits(d.sedimentMassInitial, cells[13]);
        ExpectSameBits(d.probes[0].second, cells[14]);
        ExpectSameBits(d.probes[1].second, cells[15]);
    }
    fs::remove(path);
}

TEST(DiagnosticsWriter, NoProbes) {
    const fs::path path = TempFile("diagnostics.csv");
    {
        DiagnosticsWriter writer(path.string());
        Diagnostics d;
        writer.Write(d);
    }
    const auto lines = ReadLines(path);
    ASSERT_EQ(lines.size(), 2u);
    EXPECT_EQ(lines[0],
              "time,step,dt,n_fluid,ppe_iterations,ppe_residual,max_density_error,"
              "kinetic_energy,fluid_volume,suspended_volume,deposited_volume,"
              "sediment_mass_error,sediment_mass,sediment_mass_initial");
    EXPECT_EQ(lines[1], "0,0,0,0,0,0,0,0,0,0,0,0,0,0");
    fs::remove(path);
}

TEST(DiagnosticsWriter, ProbeColumnsMustMatchTheHeader) {
    const fs::path path = TempFile("diagnostics.csv");
    {
        DiagnosticsWriter writer(path.string());
        writer.Write(MakeRow(0, 0));
        Diagnostics renamed = MakeRow(1, 1);
        renamed.probes[1].first = "other";
        EXPECT_THROW(writer.Write(renamed), std::runtime_error);
        Diagnostics fewer = MakeRow(1, 1);
        fewer.probes.pop_back();
        EXPECT_THROW(writer.Write(fewer), std::runtime_error);
    }
    EXPECT_EQ(ReadLines(path).size(), 2u);
    fs::remove(path);
}

TEST(DiagnosticsWriter, UnwritablePathThrows) {
    EXPECT_THROW(DiagnosticsWriter("/nonexistent_dir_nigori/diagnostics.csv"), std::runtime_error);
}

TEST(DiagnosticsWriter, AFailedWriteLeavesNoPartialRow) {
    // A write that stops part-way (a full disk; here the file-size limit, which fails the same
    // way with EFBIG): the file is cut back to its last whole row, so a resume reads every row
    // and the file never ends in half a row.
    const fs::path path = TempFile("cut.csv");
    std::FILE* file = DiagnosticsWriter::OpenTimeCsv(path.string(), false, 0, "time,value");
    ASSERT_NE(file, nullptr);
    for (int k = 0; k < 20; ++k)
        DiagnosticsWriter::AppendRows(file, path.string(), std::to_string(k) + ",1.5\n");
    std::ifstream in(path, std::ios::binary);
    const std::string before((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
    ASSERT_EQ(before.back(), '\n');
    std::string block;
    for (int k = 20; k < 40; ++k) block += std::to_string(k) + ",2.5\n";

    std::string message;
    {
        const testing::FileSizeLimit limit(before.size() + 10);  // 10 bytes of the block fit
        ASSERT_TRUE(limit.Set());
        try {
            DiagnosticsWriter::AppendRows(file, path.string(), block);
        } catch (const std::runtime_error& e) {
            message = e.what();
        }
    }
    std::fclose(file);

    EXPECT_NE(message.find("cannot write '" + path.string() + "'"), std::string::npos) << message;
    std::ifstream again(path, std::ios::binary);
    const std::string after((std::istreambuf_iterator<char>(again)),
                            std::istreambuf_iterator<char>());
    EXPECT_EQ(after, before);  // nothing of the failed block, nothing of the rows before lost
    fs::remove(path);
}

}  // namespace
}  // namespace nigori

// deposit.csv: rows per bed particle, areal mass that integrates to the deposited volume.
#include "io/deposit_writer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace nigori {
namespace {

namespace fs = std::filesystem;

TEST(DepositWriter, AreaMassIntegratesToDepositedVolume) {
    SimulationSettings s;
    s.particles.spacing = 0.005;
    s.fluidBlocks.push_back({"turbid", Vec2(0, 0), Vec2(0.05, 0.05), 1000.0});
    s.fluidBlocks[0].concentration = 0.1;
    s.walls.push_back({"box", {Vec2(0, 0.08), Vec2(0, 0), Vec2(0.05, 0), Vec2(0.05, 0.08)}, true});
    s.sediment.model = SettlingModelKind::Model1;
    Simulation sim(s);
    const fs::path path = fs::temp_directory_path() / "nigori_deposit_test.csv";
    {
        DepositWriter writer(path.string());
        writer.Write(sim);
        for (int k = 0; k < 200; ++k) ASSERT_EQ(sim.Step(), StepOk);
        writer.Write(sim);
    }
    std::ifstream in(path);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "time,x,y,mass_per_area");
    std::vector<std::vector<double>> rows;
    while (std::getline(in, line)) {
        std::stringstream ss(line);
        std::vector<double> r;
        for (std::string cell; std::getline(ss, cell, ',');) r.push_back(std::stod(cell));
        ASSERT_EQ(r.size(), 4u) << line;
        rows.push_back(r);
    }
    ASSERT_EQ(rows.size() % 2, 0u);
    const std::size_t bed = rows.size() / 2;
    EXPECT_GE(bed, 10u);  // the floor of a 0.05 m box at d0 = 5 mm, its corners and sides
    double prevX = -1, integral = 0;
    for (std::size_t k = 0; k < bed; ++k) {
        EXPECT_EQ(rows[k][0], 0.0);
        EXPECT_EQ(rows[k][3], 0.0);
        const auto& r = rows[bed + k];
        EXPECT_EQ(r[0], static_cast<double>(sim.Time()));
        EXPECT_GE(r[1], prevX);  // sorted by x
        prevX = r[1];
        EXPECT_GE(r[3], 0.0);
        integral += r[3] * s.particles.spacing / s.sediment.rhoS;  // m^3/m
    }
    const double deposited = sim.DepositedVolume();
    EXPECT_GT(deposited, 0);
    EXPECT_NEAR(integral, deposited, 1e-12 * deposited);
    fs::remove(path);
}

// Issue 15 item 13: on resume deposit.csv was read and rewritten in place (a kill in between
// lost its rows) and a torn last line was kept; now the rows up to the checkpoint are kept
// through an atomic rewrite, and a partial line is dropped.
TEST(DepositWriter, ResumeKeepsTheRowsUpToTheCheckpointAndDropsATornLine) {
    const fs::path path = fs::temp_directory_path() / "nigori_deposit_resume_test.csv";
    {
        std::ofstream out(path);
        out << "time,x,y,mass_per_area\n0,0.1,0,1\n0,0.2,0,2\n0.5,0.1,0,3\n0.5,0.2,0,4\n1,0.1,0,"
               "5\n0.7,0.";
    }
    { DepositWriter writer(path.string(), true, 0.5, 0); }
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    EXPECT_EQ(text.str(),
              "time,x,y,mass_per_area\n0,0.1,0,1\n0,0.2,0,2\n0.5,0.1,0,3\n0.5,0.2,0,4\n");
    EXPECT_FALSE(fs::exists(path.string() + ".tmp"));
    fs::remove(path);
}

}  // namespace
}  // namespace nigori

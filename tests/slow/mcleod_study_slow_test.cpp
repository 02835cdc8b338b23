// The whole McLeod study (tools/study-mcleod at the demo resolution, to time.end): the
// shoreline run, both branches, the report; then the sediment budget and the front. Slow:
// some minutes on 2 cores.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// Column `name` of a CSV as numbers (strtod: subnormal values are fine).
std::vector<double> Column(const fs::path& p, const std::string& name) {
    std::stringstream ss(Read(p));
    std::string line;
    std::getline(ss, line);
    std::vector<std::string> header;
    std::stringstream hs(line);
    for (std::string c; std::getline(hs, c, ',');) header.push_back(c);
    std::size_t col = header.size();
    for (std::size_t k = 0; k < header.size(); ++k)
        if (header[k] == name) col = k;
    EXPECT_LT(col, header.size()) << name << " not in " << p;
    std::vector<double> out;
    while (std::getline(ss, line)) {
        std::stringstream ls(line);
        std::string cell;
        for (std::size_t k = 0; k <= col && std::getline(ls, cell, ','); ++k) {
        }
        out.push_back(cell.empty() ? std::nan("") : std::strtod(cell.c_str(), nullptr));
    }
    return out;
}

TEST(McLeodStudySlow, DemoStudyEndToEnd) {
    const fs::path out =
        fs::temp_directory_path() / ("nigori_mcleod_slow_" + std::to_string(getpid()));
    fs::remove_all(out);
    const std::string cmd = std::string("NIGORI=") + NIGORI_BINARY_DIR + "/bin/nigori " +
                            NIGORI_SOURCE_DIR + "/tools/study-mcleod --demo -o " + out.string() +
                            " > " + out.string() + ".log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << Read(out.string() + ".log");
    for (const char* f : {"report.md", "front.png", "deposit.png", "suspension.png",
                          "panels_model_1.png", "panels_model_2.png"})
        EXPECT_TRUE(fs::exists(out / "report" / f)) << f;
    const double released = 0.00667 * (300.0 / 2220.0) * 3220.0;
    for (const char* model : {"model_1", "model_2"}) {
        const auto mass = Column(out / model / "diagnostics.csv", "sediment_mass");
        ASSERT_FALSE(mass.empty());
        for (double m : mass) EXPECT_NEAR(m, released, 1e-3 * released) << model;
        const auto xf = Column(out / model / "front.csv", "x_front");
        const auto tf = Column(out / model / "front.csv", "t_f");
        ASSERT_FALSE(xf.empty());
        double best = -1e9, retreat = 0;
        for (double x : xf) {
            if (std::isnan(x)) continue;  // no current at that time
            retreat = std::max(retreat, best - x);
            best = std::max(best, x);
        }
        std::printf("%s: t_f = %.1f s at the end, front %.3f m, largest step back %.4f m\n", model,
                    tf.back(), xf.back(), retreat);
        double furthest = -1e9;
        for (double x : xf)
            if (!std::isnan(x)) furthest = std::max(furthest, x);
        EXPECT_GT(furthest, 0.0);
        EXPECT_LE(retreat, std::sqrt(2.0) * 0.01) << model;  // the probe's resolution at 1 cm
    }
    // A second run reuses everything: no step is taken again.
    ASSERT_EQ(std::system(cmd.c_str()), 0) << Read(out.string() + ".log");
    const std::string log = Read(out.string() + ".log");
    EXPECT_NE(log.find("model_1: already done"), std::string::npos) << log;
    EXPECT_NE(log.find("model_2: already done"), std::string::npos) << log;
    fs::remove_all(out);
    fs::remove(out.string() + ".log");
}

}  // namespace

// DiffCases and the state-describing keys (what a branch or resume from a checkpoint may not
// change).
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include "case/case_loader.h"

namespace nigori {
namespace {

const std::string kCase = R"(schema_version = 1
name = "tiny"
[[fluid]]
box = [0.0, 0.0, 0.4, 0.2]
[[wall]]
points = [[0.0, 1.0], [0.0, 0.0], [1.0, 0.0]]
[[probe]]
kind = "front"
)";

TEST(CaseDiff, SameCaseHasNoChanges) {
    const Case a = LoadCaseString(kCase, "tiny.toml");
    EXPECT_TRUE(DiffCases(a, a).empty());
    // The resolved text loads to the same case.
    EXPECT_TRUE(DiffCases(a, LoadCaseString(ResolvedToml(a), "resolved")).empty());
}

TEST(CaseDiff, ReportsPhysicsChangesWithValues) {
    const Case a = LoadCaseString(kCase, "tiny.toml");
    const Case b = LoadCaseString(kCase, "tiny.toml", {"time.cfl=0.05", "scheme.ds=false"});
    const auto changes = DiffCases(a, b);
    ASSERT_EQ(changes.size(), 2u);
    EXPECT_EQ(changes[0].path, "time.cfl");
    EXPECT_EQ(changes[0].before, "0.1");
    EXPECT_EQ(changes[0].after, "0.05");
    EXPECT_FALSE(changes[0].describesState);
    EXPECT_EQ(changes[1].path, "scheme.ds");
    EXPECT_EQ(changes[1].after, "false");
}

TEST(CaseDiff, StateDescribingKeysAreFlagged) {
    const Case a = LoadCaseString(kCase, "tiny.toml");
    for (const std::string set :
         {"particles.spacing=0.02", "particles.smoothing_ratio=1.5", "fluid.0.box=[0, 0, 0.3, 0.2]",
          "fluid.0.density=1020", "wall.0.points=[[0, 1], [0, 0], [2, 0]]"}) {
        const auto changes = DiffCases(a, LoadCaseString(kCase, "tiny.toml", {set}));
        ASSERT_EQ(changes.size(), 1u) << set;
        EXPECT_TRUE(changes[0].describesState) << set;
    }
    // A wall's solid side, on a wall away from the fluid (the tank's, turned, would take every
    // fluid particle: a case refused). Walked down, its solid side (left: +x) faces away from
    // the fluid, also along its extension beyond the ends, which the builder counts
    // (SignedDistance).
    const std::string twoWalls = kCase + "[[wall]]\npoints = [[2, 1], [2, 0.5]]\n";
    const auto side = DiffCases(LoadCaseString(twoWalls, "tiny.toml"),
                                LoadCaseString(twoWalls, "tiny.toml", {"wall.1.solid_side=left"}));
    ASSERT_EQ(side.size(), 1u);
    EXPECT_EQ(side[0].path, "wall[1].solid_side");
    EXPECT_TRUE(side[0].describesState);
    const auto domain = DiffCases(
        a, LoadCaseString(kCase, "tiny.toml", {"domain.lower=[-1, -1]", "domain.upper=[2, 2]"}));
    ASSERT_EQ(domain.size(), 2u);
    EXPECT_TRUE(domain[0].describesState && domain[1].describesState);
    EXPECT_EQ(domain[0].before, "");  // automatic: not in the resolved case
    // Probes and outputs are not.
    for (const std::string set :
         {"probe.0.band=0.01", "output.checkpoint_every=0.1", "water.viscosity=0", "time.end=3"}) {
        const auto changes = DiffCases(a, LoadCaseString(kCase, "tiny.toml", {set}));
        ASSERT_EQ(changes.size(), 1u) << set;
        EXPECT_FALSE(changes[0].describesState) << set;
    }
}

TEST(CaseDiff, AnExtraBlockIsOneChange) {
    const Case a = LoadCaseString(kCase, "tiny.toml");
    const Case b = LoadCaseString(kCase + "[[wall]]\npoints = [[2, 0], [3, 0]]\n", "tiny.toml");
    const auto changes = DiffCases(a, b);
    ASSERT_EQ(changes.size(), 1u);
    EXPECT_EQ(changes[0].path, "wall[1]");
    EXPECT_TRUE(changes[0].describesState);
    EXPECT_EQ(changes[0].before, "");
    EXPECT_EQ(changes[0].after, "[[wall]]");
}

TEST(CaseDiff, CheckpointKeysHaveDefaults) {
    const Case a = LoadCaseString(kCase, "tiny.toml");
    EXPECT_EQ(a.output.checkpointEvery, Real(0.5));
    EXPECT_EQ(a.output.checkpointWallMinutes, Real(0));
    EXPECT_EQ(a.output.checkpointKeep, 0);
    const Case b = LoadCaseString(kCase, "tiny.toml", {"output.checkpoint_keep=3"});
    EXPECT_EQ(b.output.checkpointKeep, 3);
    EXPECT_THROW(LoadCaseString(kCase, "tiny.toml", {"output.checkpoint_keep=-1"}), CaseError);
    EXPECT_THROW(LoadCaseString(kCase, "tiny.toml", {"output.checkpoint_every=-1"}), CaseError);
}

TEST(CaseDiff, ReadmeNamesTheStateDescribingTables) {
    std::ifstream in(std::string(NIGORI_SOURCE_DIR) + "/cases/README.md");
    std::stringstream text;
    text << in.rdbuf();
    const std::string readme = text.str();
    const auto section = readme.find("## Settings that describe the state");
    ASSERT_NE(section, std::string::npos);
    const std::string body = readme.substr(section, readme.find("\n## ", section + 1) - section);
    std::set<std::string> tables;
    for (const KeyDoc& k : CaseKeys()) {
        if (!k.describesState) continue;
        const std::string table = k.path.substr(0, k.path.find_first_of(".["));
        tables.insert(table);
        const std::string key = k.path.substr(k.path.find_last_of('.') + 1);
        EXPECT_NE(body.find("`" + key + "`"), std::string::npos) << k.path;
    }
    for (const std::string& t : tables) {
        EXPECT_TRUE(body.find("`[" + t + "]`") != std::string::npos ||
                    body.find("`[[" + t + "]]`") != std::string::npos)
            << t;
    }
    // Whole tables, plus sediment.rho_s (the mixture densities were made with it).
    EXPECT_EQ(tables, (std::set<std::string>{"particles", "domain", "fluid", "wall", "sediment",
                                             "slope_tank", "inlet"}));
}

}  // namespace
}  // namespace nigori

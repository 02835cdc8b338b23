// Shapes and initial fields of fluid blocks (issue 17 items 1 and 2): polygons, a formula-cut
// free surface, velocity and concentration formulas, and the errors that name key, line and
// the place in the formula.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "case/case_loader.h"
#include "core/geometry.h"
#include "core/simulation.h"
#include "tests/support/case_errors.h"

namespace nigori {
namespace {

std::string Block(const std::string& keys) {
    return "schema_version = 1\n[particles]\nspacing = 0.01\n[sediment]\nrho_s = 2650.0\n"
           "[[fluid]]\n" +
           keys + "\n";
}

std::string ErrorOf(const std::string& text) { return testing::CaseErrorOf(text, "shape.toml"); }
using testing::Contains;

/// The fluid particles a case makes.
ParticleArrays FluidOf(const std::string& text) {
    const Case c = LoadCaseString(text, "shape.toml");
    ParticleArrays p;
    BuildParticles(c.sim, p);
    return p;
}

TEST(Shapes, PolygonIsFilledOnTheLattice) {
    // A right triangle of legs 0.4 and 0.2: area 0.04 m^2, 400 lattice cells.
    const ParticleArrays p = FluidOf(Block("polygon = [[0.0, 0.0], [0.4, 0.0], [0.0, 0.2]]"));
    std::size_t n = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        ++n;
        EXPECT_LT(p.x[i].x() / 0.4 + p.x[i].y() / 0.2, 1.0) << i;  // inside the hypotenuse
    }
    EXPECT_NEAR(static_cast<double>(n), 400.0, 0.05 * 400);
    // The resolved case keeps the polygon and reads back to the same particles.
    const Case c = LoadCaseString(Block("polygon = [[0.0, 0.0], [0.4, 0.0], [0.0, 0.2]]"), "s");
    const std::string resolved = ResolvedToml(c);
    EXPECT_TRUE(Contains(resolved, "polygon = [[0.0, 0.0], [0.4, 0.0], [0.0, 0.2]]"));
    EXPECT_EQ(ResolvedToml(LoadCaseString(resolved, "r.toml")), resolved);
}

TEST(Shapes, BelowCutsTheFreeSurface) {
    const std::string surface = "0.1 + 0.02*cos(pi*x/0.4)";
    const ParticleArrays p =
        FluidOf(Block("box = [0.0, 0.0, 0.4, 0.2]\nbelow = \"" + surface + "\""));
    // The top particle of every column lies below the surface and within a spacing of it.
    std::vector<double> top(40, -1);
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        const auto col = static_cast<std::size_t>(p.x[i].x() / 0.01);
        top[col] = std::max(top[col], static_cast<double>(p.x[i].y()));
    }
    for (std::size_t k = 0; k < top.size(); ++k) {
        const double x = (k + 0.5) * 0.01;
        const double y = 0.1 + 0.02 * std::cos(std::numbers::pi * x / 0.4);
        EXPECT_LT(top[k], y) << x;
        EXPECT_GE(top[k], y - 0.01) << x;
    }
}

TEST(Shapes, VelocityAndConcentrationFormulas) {
    const ParticleArrays p =
        FluidOf(Block("box = [0.0, 0.0, 1.0, 1.0]\n"
                      "velocity = [\"sin(pi*x)*cos(pi*y)\", \"-cos(pi*x)*sin(pi*y)\"]\n"
                      "concentration = \"x < 0.5 ? 0.1 : 0\""));
    int turbid = 0;
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        const double x = p.x[i].x(), y = p.x[i].y(), pi = std::numbers::pi;
        EXPECT_NEAR(p.u[i].x(), std::sin(pi * x) * std::cos(pi * y), 1e-14);
        EXPECT_NEAR(p.u[i].y(), -std::cos(pi * x) * std::sin(pi * y), 1e-14);
        const double c = x < 0.5 ? 0.1 : 0;
        EXPECT_EQ(p.c[i], c);
        EXPECT_NEAR(p.rho[i], 1000 + 1650 * c, 1e-12);
        turbid += c > 0;
    }
    EXPECT_EQ(turbid, 5000);
    // Numbers still work, and a number of velocity reads back as a number.
    const Case c = LoadCaseString(Block("box = [0.0, 0.0, 0.1, 0.1]\nvelocity = [0.5, \"0.1*y\"]\n"
                                        "concentration = 0.05"),
                                  "s");
    const std::string resolved = ResolvedToml(c);
    EXPECT_TRUE(Contains(resolved, "velocity = [0.5, \"0.1*y\"]"));
    EXPECT_TRUE(Contains(resolved, "concentration = 0.05"));
    EXPECT_EQ(ResolvedToml(LoadCaseString(resolved, "r.toml")), resolved);
    Simulation sim(c.sim);
    EXPECT_GT(sim.Particles().u[sim.Particles().Size() - 1].x(), 0.49);
}

TEST(Shapes, BadShapesAndFormulasAreRefusedNamingTheKeyAndThePlace) {
    EXPECT_TRUE(Contains(ErrorOf(Block("polygon = [[0, 0], [1, 1], [1, 0], [0, 1]]")),
                         "fluid[0].polygon: is self-intersecting"));
    EXPECT_TRUE(
        Contains(ErrorOf(Block("polygon = [[0, 0], [1, 1]]")), "fluid[0].polygon: has 2 points"));
    EXPECT_TRUE(Contains(ErrorOf(Block("box = [0, 0, 1, 1]\npolygon = [[0, 0], [1, 0], [0, 1]]")),
                         "fluid[0].polygon: is given with box"));
    EXPECT_TRUE(Contains(ErrorOf(Block("density = 1000.0")), "fluid[0].box: missing (required)"));
    // Syntax: the file, line, key and the position in the formula.
    const std::string syntax = ErrorOf(Block("box = [0, 0, 1, 1]\nbelow = \"0.5 + sin(pi*x\""));
    EXPECT_TRUE(Contains(syntax, "shape.toml:8:")) << syntax;
    EXPECT_TRUE(Contains(syntax, "fluid[0].below: \"0.5 + sin(pi*x\" does not parse")) << syntax;
    EXPECT_TRUE(Contains(ErrorOf(Block("box = [0, 0, 1, 1]\nvelocity = [\"z*2\", 0]")),
                         "does not parse at position 1"));
    // Not finite at a lattice point: named.
    EXPECT_TRUE(Contains(ErrorOf(Block("box = [0, 0, 0.1, 0.1]\nvelocity = [\"1/(x-0.005)\", 0]")),
                         "fluid[0].velocity: the velocity is not finite at the lattice point "
                         "(0.005, 0.005)"));
    EXPECT_TRUE(
        Contains(ErrorOf(Block("box = [0, 0, 0.1, 0.1]\nconcentration = \"x > 0.05 ? 2 : 0\"")),
                 "fluid[0].concentration: \"x > 0.05 ? 2 : 0\" is 2.0, outside [0, 1), at the "
                 "lattice point (0.055, 0.005)"));
    EXPECT_TRUE(Contains(ErrorOf(Block("box = [0, 0, 1, 1]\nconcentration = 2")),
                         "fluid[0].concentration: 2.0 is out of range"));
    EXPECT_TRUE(Contains(ErrorOf(Block("box = [0, 0, 1, 1]\nvelocity = [1, 2, 3]")),
                         "expected [a, b]: two numbers or formula strings"));
}

}  // namespace
}  // namespace nigori

namespace nigori {
namespace {

// A wall walked with its solid side towards the fluid takes every particle of the block: the
// case is refused (it used to run to its end with no fluid and exit 0), naming the block, its
// line and the wall; a wall that takes only part of a block is fine.
TEST(Shapes, ABlockThatKeepsNoParticleIsRefusedNamingTheWall) {
    const std::string tank =
        "[[wall]]\nname = \"tank\"\npoints = [[0.0, 0.6], [0.0, 0.0], [0.6, 0.0], [0.6, 0.6]]\n";
    const std::string gate = "[[wall]]\nname = \"gate\"\npoints = [[0.146, 0.0], [0.146, 0.35]]\n";
    const std::string column = Block("box = [0.0, 0.0, 0.146, 0.292]") + tank;
    const std::string e = ErrorOf(column + gate + "solid_side = \"left\"\n");
    EXPECT_TRUE(Contains(e, "shape.toml:7:")) << e;  // the line of fluid[0].box
    EXPECT_TRUE(Contains(e, "fluid[0].box: keeps no particle")) << e;
    EXPECT_TRUE(Contains(e, "wall 'gate', whose solid_side is \"left\"")) << e;
    EXPECT_EQ(ErrorOf(column + gate), "");  // solid on the right: the column stays
    // Part of a block behind a wall: the rest stays, and the case loads.
    EXPECT_EQ(ErrorOf(Block("box = [0.0, 0.0, 0.3, 0.292]") + tank + gate), "");
}

// A block smaller than one spacing, or a polygon round no lattice site, keeps no particle
// either: refused (both ran silently, the first as a clear-water run, the second with no fluid).
TEST(Shapes, ABlockSmallerThanTheSpacingIsRefused) {
    const std::string small = ErrorOf(Block("box = [0.0, 0.0, 0.005, 0.5]"));
    EXPECT_TRUE(Contains(small, "shape.toml:7:")) << small;
    EXPECT_TRUE(Contains(small, "fluid[0].box: keeps no particle: it is 0.005 m wide")) << small;
    EXPECT_TRUE(Contains(small, "in width")) << small;
    // A thin band along y = x + d0/2, two spacings across, between the sites' centres.
    const std::string sliver =
        ErrorOf(Block("polygon = [[0.0, 0.0045], [0.02, 0.0245], [0.02, 0.0255], [0.0, 0.0055]]"));
    EXPECT_TRUE(Contains(sliver, "fluid[0].polygon: keeps no particle: no site")) << sliver;
    EXPECT_EQ(ErrorOf(Block("box = [0.0, 0.0, 0.01, 0.01]")), "");  // one particle is a block
}

}  // namespace
}  // namespace nigori

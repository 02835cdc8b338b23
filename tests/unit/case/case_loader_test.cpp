// Tests of the case loader: strictness (unknown keys, types, values), overrides, the resolved
// round trip, and that cases/README.md documents every key.
#include "case/case_loader.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace nigori {
namespace {

/// A point in Real precision (Real may be float).
Vec2 V(double x, double y) { return Vec2(Real(x), Real(y)); }

/// Passes if text contains part; the failure message shows both.
testing::AssertionResult Contains(const std::string& text, const std::string& part) {
    if (text.find(part) != std::string::npos) {
        return testing::AssertionSuccess();
    }
    return testing::AssertionFailure()
           << "\n  \"" << text << "\"\ndoes not contain\n  \"" << part << "\"";
}

/// A small valid case; line numbers matter to the tests below.
const std::string kMinimal = R"(schema_version = 1
name = "tiny"

[time]
end = 0.5

[[fluid]]
box = [0.0, 0.0, 0.4, 0.2]

[[wall]]
points = [[0.0, 1.0], [0.0, 0.0], [1.0, 0.0]]

[[probe]]
kind = "front"

[[probe]]
kind = "pressure"
name = "p_wall"
position = [1.0, 0.05]
)";

/// The message of the CaseError that loading text throws ("" if it loads).
std::string ErrorOf(const std::string& text, const std::vector<std::string>& overrides = {}) {
    try {
        LoadCaseString(text, "test.toml", overrides);
    } catch (const CaseError& e) {
        return e.what();
    }
    return "";
}

/// kMinimal with extra text inserted after line `after` (1-based).
std::string WithLine(int after, const std::string& line) {
    std::istringstream in(kMinimal);
    std::string out;
    int n = 0;
    for (std::string l; std::getline(in, l);) {
        out += l + "\n";
        if (++n == after) {
            out += line + "\n";
        }
    }
    return out;
}

TEST(CaseLoader, MinimalCaseLoadsWithDefaults) {
    const Case c = LoadCaseString(kMinimal, "cases/tiny_dam.toml");
    EXPECT_EQ(c.name, "tiny");
    EXPECT_EQ(c.sourcePath, "cases/tiny_dam.toml");
    EXPECT_EQ(c.sim.time.end, Real(0.5));
    EXPECT_EQ(c.sim.time.cfl, Real(0.1));
    EXPECT_EQ(c.sim.particles.spacing, Real(0.01));
    EXPECT_EQ(c.sim.fluid.gravity, V(0.0, -9.81));
    EXPECT_TRUE(c.sim.domain.automatic);
    ASSERT_EQ(c.sim.fluidBlocks.size(), 1u);
    EXPECT_EQ(c.sim.fluidBlocks[0].name, "fluid0");
    EXPECT_EQ(c.sim.fluidBlocks[0].density, Real(1000.0));
    EXPECT_EQ(c.sim.fluidBlocks[0].upper, V(0.4, 0.2));
    ASSERT_EQ(c.sim.walls.size(), 1u);
    EXPECT_EQ(c.sim.walls[0].name, "wall0");
    EXPECT_TRUE(c.sim.walls[0].solidOnRight);
    EXPECT_EQ(c.sim.walls[0].points.size(), 3u);
    ASSERT_EQ(c.sim.probes.size(), 2u);
    EXPECT_EQ(c.sim.probes[0].kind, ProbeKind::Front);
    EXPECT_EQ(c.sim.probes[0].name, "front_x");
    EXPECT_EQ(c.sim.probes[1].kind, ProbeKind::Pressure);
    EXPECT_EQ(c.sim.probes[1].position, V(1.0, 0.05));
}

TEST(CaseLoader, DefaultNameIsFileStem) {
    const std::string text = "schema_version = 1\n[[fluid]]\nbox = [0, 0, 1, 1]\n";
    EXPECT_EQ(LoadCaseString(text, "some/dir/dam_break.toml").name, "dam_break");
    EXPECT_EQ(LoadCaseString(text, "<string>").name, "case");
}

TEST(CaseLoader, FluidDensityDefaultsToWaterDensity) {
    const Case c = LoadCaseString(
        "schema_version = 1\n[water]\ndensity = 1025\n[[fluid]]\nbox = [0, 0, 1, 1]\n"
        "[[fluid]]\nbox = [2, 0, 3, 1]\ndensity = 1100.5\n",
        "t.toml");
    EXPECT_EQ(c.sim.fluidBlocks[0].density, Real(1025.0));
    EXPECT_EQ(c.sim.fluidBlocks[1].density, Real(1100.5));
}

TEST(CaseLoader, UnknownTopLevelKeyNamesLineAndKey) {
    const std::string message = ErrorOf(WithLine(2, "spacing = 0.02"));
    EXPECT_TRUE(Contains(message, "test.toml:3:1: spacing: unknown key"));
    EXPECT_TRUE(Contains(message, "did you mean `particles.spacing`?"));
}

TEST(CaseLoader, UnknownKeyInTableSuggestsClosest) {
    const std::string message = ErrorOf(WithLine(5, "cfll = 0.2"));
    EXPECT_TRUE(Contains(message, "test.toml:6:1: time.cfll: unknown key"));
    EXPECT_TRUE(Contains(message, "did you mean `time.cfl`?"));
}

TEST(CaseLoader, UnknownKeyInProbeNamesLineAndFullKey) {
    // Line 19 of kMinimal is `position = [1.0, 0.05]` of the second probe.
    const std::string message = ErrorOf(WithLine(19, "positon = [1.0, 0.0]"));
    EXPECT_TRUE(Contains(message, "test.toml:20:1: probe[1].positon: unknown key"));
    EXPECT_TRUE(Contains(message, "did you mean `probe[1].position`?"));
}

TEST(CaseLoader, UnknownTableIsReported) {
    const std::string message = ErrorOf(kMinimal + "\n[tme]\nend = 2\n");
    EXPECT_TRUE(Contains(message, "tme: unknown key"));
    EXPECT_TRUE(Contains(message, "did you mean `time`?"));
}

TEST(CaseLoader, WrongTypeNamesLineAndKey) {
    const std::string message = ErrorOf(WithLine(5, "max_dt = \"small\""));
    EXPECT_TRUE(Contains(message,
                         "test.toml:6:10: time.max_dt: expected a number, got string "
                         "\"small\""));
}

TEST(CaseLoader, IntegerIsAcceptedForReal) {
    const Case c = LoadCaseString(WithLine(5, "max_dt = 1"), "t.toml");
    EXPECT_EQ(c.sim.time.maxDt, Real(1.0));
    EXPECT_EQ(c.sim.time.end, Real(0.5));
}

TEST(CaseLoader, RealIsRejectedForInteger) {
    const std::string message = ErrorOf(kMinimal + "[pressure]\nmax_iterations = 10.5\n");
    EXPECT_TRUE(Contains(message, "pressure.max_iterations: expected an integer, got float 10.5"));
}

TEST(CaseLoader, WrongTypeInArrayElement) {
    const std::string message = ErrorOf(kMinimal + "[physics]\ngravity = [0, \"down\"]\n");
    EXPECT_TRUE(Contains(message, "physics.gravity: y: expected a number, got string \"down\""));
}

TEST(CaseLoader, BadEnumListsAllowedValues) {
    const std::string message = ErrorOf(kMinimal + "[pressure]\npreconditioner = \"ilu\"\n");
    EXPECT_TRUE(Contains(message, "pressure.preconditioner"));
    EXPECT_TRUE(Contains(message, "\"ilu\" is not allowed"));
    EXPECT_TRUE(Contains(message, "\"jacobi\" | \"ic\""));
}

TEST(CaseLoader, OutOfRangeValueShowsRange) {
    const std::string message = ErrorOf(WithLine(5, "cfl = 0.7"));
    EXPECT_TRUE(Contains(message,
                         "test.toml:6:7: time.cfl: 0.7 is out of range; allowed: (0, "
                         "0.5]"));
}

TEST(CaseLoader, NonFiniteNumberIsRejected) {
    const std::string message = ErrorOf(WithLine(5, "max_dt = nan"));
    EXPECT_TRUE(Contains(message, "time.max_dt: expected a finite number"));
}

TEST(CaseLoader, MissingSchemaVersionSaysHowToFix) {
    const std::string message = ErrorOf(kMinimal.substr(kMinimal.find('\n') + 1));
    EXPECT_TRUE(Contains(message, "schema_version"));
    EXPECT_TRUE(Contains(message, "add `schema_version = 1`"));
}

TEST(CaseLoader, SchemaVersionTwoIsRejected) {
    const std::string message =
        ErrorOf("schema_version = 2\n" + kMinimal.substr(kMinimal.find('\n')));
    EXPECT_TRUE(Contains(message,
                         "test.toml:1:18: schema_version: schema_version 2 is not "
                         "supported"));
}

TEST(CaseLoader, MissingFluidIsRejected) {
    const std::string message = ErrorOf("schema_version = 1\n");
    EXPECT_TRUE(
        Contains(message, "fluid: at least one [[fluid]] block (or a [slope_tank]) is required"));
}

TEST(CaseLoader, FluidTableInsteadOfArrayIsRejected) {
    const std::string message = ErrorOf("schema_version = 1\n[fluid]\nbox = [0, 0, 1, 1]\n");
    EXPECT_TRUE(Contains(message, "write [[fluid]], not [fluid]"));
}

TEST(CaseLoader, MissingRequiredBlockKeyPointsAtBlock) {
    const std::string message = ErrorOf("schema_version = 1\n\n[[fluid]]\nname = \"a\"\n");
    EXPECT_TRUE(Contains(message, "fluid[0].box: missing (required)"));
    EXPECT_TRUE(Contains(message, "test.toml:3:"));
}

TEST(CaseLoader, ProbeRules) {
    const std::string fluid = "schema_version = 1\n[[fluid]]\nbox = [0, 0, 1, 1]\n";
    EXPECT_TRUE(Contains(ErrorOf(fluid + "[[probe]]\nkind = \"pressure\"\nposition = [0, 0]\n"),
                         "probe[0].name: missing"));
    EXPECT_TRUE(Contains(ErrorOf(fluid + "[[probe]]\nkind = \"pressure\"\nname = \"p\"\n"),
                         "probe[0].position: missing"));
    EXPECT_TRUE(
        Contains(ErrorOf(fluid + "[[probe]]\nkind = \"pressure\"\nname = \"p\"\nposition = [0, 0]\n"
                                 "band = 0.1\n"),
                 "probe[0].band: applies only to front and current_front probes"));
    EXPECT_TRUE(
        Contains(ErrorOf(fluid + "[[probe]]\nkind = \"front\"\n[[probe]]\nkind = \"front\"\n"),
                 "probe[1].name: probe name \"front_x\" is already used by probe[0]"));
    EXPECT_TRUE(Contains(ErrorOf(fluid + "[[probe]]\nkind = \"front\"\nname = \"dt\"\n"),
                         "probe[0].name: \"dt\" is a diagnostics column"));
    EXPECT_TRUE(Contains(ErrorOf(fluid + "[[probe]]\nkind = \"front\"\nname = \"front x\"\n"),
                         "may contain only letters, digits and _"));
    EXPECT_TRUE(Contains(ErrorOf(fluid + "[[probe]]\nname = \"x\"\n"),
                         "probe[0].kind: missing (required)"));
}

TEST(CaseLoader, CrossKeyAndGeometryRules) {
    const std::string fluid = "schema_version = 1\n[[fluid]]\nbox = [0, 0, 1, 1]\n";
    EXPECT_TRUE(Contains(ErrorOf(fluid + "[time]\nmin_dt = 0.01\nmax_dt = 0.001\n"),
                         "time.min_dt: time.min_dt (0.01) must be less than time.max_dt"));
    EXPECT_TRUE(Contains(ErrorOf(fluid + "[domain]\nlower = [0, 0]\n"),
                         "domain.lower: domain.upper must be given too"));
    EXPECT_TRUE(Contains(ErrorOf(fluid + "[domain]\nlower = [0, 0]\nupper = [1, 0]\n"),
                         "domain.upper: [1.0, 0.0] must exceed domain.lower"));
    EXPECT_TRUE(Contains(ErrorOf("schema_version = 1\n[[fluid]]\nbox = [0, 0, 0, 1]\n"),
                         "fluid[0].box: needs x1 > x0"));
    EXPECT_TRUE(Contains(ErrorOf(fluid + "[[wall]]\npoints = [[0, 0]]\n"),
                         "wall[0].points: needs at least 2 points"));
    EXPECT_TRUE(Contains(ErrorOf(fluid + "[[wall]]\npoints = [[0, 0], [1, 0], [1, 0]]\n"),
                         "points 1 and 2 are both [1.0, 0.0]"));

    const Case c = LoadCaseString(fluid + "[domain]\nlower = [-1, -1]\nupper = [2, 3]\n", "t");
    EXPECT_FALSE(c.sim.domain.automatic);
    EXPECT_EQ(c.sim.domain.upper, V(2, 3));
}

TEST(CaseLoader, SyntaxErrorGivesLine) {
    const std::string message = ErrorOf(WithLine(5, "cfl = = 0.2"));
    EXPECT_TRUE(Contains(message, "test.toml:6:"));
    EXPECT_TRUE(Contains(message, "TOML syntax error"));
}

TEST(CaseLoader, MissingFileIsNamed) {
    try {
        LoadCaseFile("/nonexistent/dir/case.toml");
        FAIL() << "no CaseError";
    } catch (const CaseError& e) {
        EXPECT_EQ(e.file, "/nonexistent/dir/case.toml");
        EXPECT_TRUE(Contains(e.what(), "/nonexistent/dir/case.toml: case file not found"));
    }
}

TEST(CaseLoader, LoadsFileFromDisk) {
    const auto path = std::filesystem::temp_directory_path() / "nigori_case_loader_test.toml";
    {
        std::ofstream out(path);
        out << kMinimal;
    }
    const Case c = LoadCaseFile(path.string(), {"time.end=2"});
    EXPECT_EQ(c.sourcePath, path.string());
    EXPECT_EQ(c.sim.time.end, Real(2.0));
    std::filesystem::remove(path);
}

TEST(CaseLoader, ErrorFieldsAreFilled) {
    try {
        LoadCaseString(WithLine(5, "cfl = 0.7"), "test.toml");
        FAIL() << "no CaseError";
    } catch (const CaseError& e) {
        EXPECT_EQ(e.file, "test.toml");
        EXPECT_EQ(e.line, 6);
        EXPECT_EQ(e.column, 7);
        EXPECT_EQ(e.key, "time.cfl");
    }
}

TEST(CaseOverrides, ValuesAreApplied) {
    const Case c =
        LoadCaseString(kMinimal, "t.toml",
                       {"time.end=2.5", "scheme.hs=false", "pressure.preconditioner=ic",
                        "physics.gravity=[0,-1.5]", "fluid.0.density=1020",
                        "probe[1].position=[0.5, 0.1]", "name=renamed", "output.dir=out/run 1"});
    EXPECT_EQ(c.sim.time.end, Real(2.5));
    EXPECT_FALSE(c.sim.scheme.hs);
    EXPECT_EQ(c.sim.pressure.preconditioner, Preconditioner::IncompleteCholesky);
    EXPECT_EQ(c.sim.fluid.gravity, V(0.0, -1.5));
    EXPECT_EQ(c.sim.fluidBlocks[0].density, Real(1020.0));
    EXPECT_EQ(c.sim.probes[1].position, V(0.5, 0.1));
    EXPECT_EQ(c.name, "renamed");
    EXPECT_EQ(c.output.dir, "out/run 1");
}

TEST(CaseOverrides, CreatesMissingTables) {
    const Case c =
        LoadCaseString(kMinimal, "t.toml", {"domain.lower=[-1,-1]", "domain.upper=[2,2]"});
    EXPECT_FALSE(c.sim.domain.automatic);
    EXPECT_EQ(c.sim.domain.lower, V(-1, -1));
}

TEST(CaseOverrides, BadValueNamesOverrideAndKey) {
    EXPECT_EQ(ErrorOf(kMinimal, {"time.end=abc"}),
              "--set time.end=abc: time.end: expected a number, got string \"abc\"");
    EXPECT_TRUE(Contains(ErrorOf(kMinimal, {"time.end=-1"}),
                         "--set time.end=-1: time.end: -1.0 is out of range; allowed: > 0"));
    EXPECT_TRUE(Contains(ErrorOf(kMinimal, {"pressure.preconditioner=lu"}),
                         "--set pressure.preconditioner=lu: pressure.preconditioner: \"lu\" is "
                         "not allowed"));
    // A cross-key rule broken by an override is reported at the override.
    EXPECT_TRUE(Contains(ErrorOf(kMinimal, {"time.min_dt=1"}),
                         "--set time.min_dt=1: time.min_dt: time.min_dt (1.0) must be less"));
}

// Issue 15 item 10: non-UTF-8 bytes through --set made a run whose checkpoints could never be
// read back.
TEST(CaseOverrides, NonUtf8TextIsRefused) {
    const std::string e = ErrorOf(kMinimal, {std::string("name=caf\xE9") + "\xFF"});
    EXPECT_TRUE(Contains(e, "--set name=caf\\xE9\\xFF")) << e;
    EXPECT_TRUE(Contains(e, "not valid UTF-8")) << e;
    // Valid multi-byte text is fine; an overlong form and a surrogate are not.
    EXPECT_EQ(ErrorOf(kMinimal, {"name=caf\xC3\xA9 \xE6\xB0\xB4"}), "");
    EXPECT_TRUE(Contains(ErrorOf(kMinimal, {"name=\xC0\xAF"}), "UTF-8"));
    EXPECT_TRUE(Contains(ErrorOf(kMinimal, {"name=\xED\xA0\x80"}), "UTF-8"));
}

// Issue 15 item 11: a dotted table header 50 000 levels deep overflowed the stack in the TOML
// parser; so would deeply nested arrays, in a file or in a --set value.
TEST(CaseLoader, DeepNestingIsRefusedBeforeParsing) {
    std::string header = "[a";
    for (int k = 0; k < 50000; ++k) header += ".a";
    header += "]\n";
    const std::string e = ErrorOf(kMinimal + header);
    EXPECT_TRUE(Contains(e, "nested more than 64 levels")) << e.substr(0, 200);
    const std::string arrays = "x = " + std::string(100000, '[') + std::string(100000, ']') + "\n";
    EXPECT_TRUE(Contains(ErrorOf(arrays + kMinimal), "nested more than")) << ErrorOf(arrays);
    EXPECT_TRUE(
        Contains(ErrorOf(kMinimal, {"time.end=" + std::string(100000, '[')}), "nested more than"));
    // Dots and brackets inside strings and comments do not count.
    EXPECT_EQ(ErrorOf(kMinimal + "# " + std::string(200, '[') + "\n"), "");
}

// Issue 15 item 13: 10 MB of unknown keys took 430 s to reject (a suggestion was computed for
// every one); the first is reported, and within the issue's 20 s hang bound.
TEST(CaseLoader, MegabytesOfUnknownKeysAreRejectedAtTheFirst) {
    std::string text = kMinimal + "[particles]\n";
    for (int i = 0; text.size() < 10'000'000; ++i)
        text += fmt::format("zz_unknown_{} = {}\n", i, i);
    const auto started = std::chrono::steady_clock::now();
    const std::string e = ErrorOf(text);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    EXPECT_TRUE(Contains(e, "particles.zz_unknown_0: unknown key")) << e.substr(0, 300);
    EXPECT_LT(seconds, 20.0);
}

TEST(CaseOverrides, UnknownKeyIsRejectedWithSuggestion) {
    const std::string message = ErrorOf(kMinimal, {"time.ends=2"});
    EXPECT_TRUE(Contains(message, "--set time.ends=2: time.ends: unknown key"));
    EXPECT_TRUE(Contains(message, "did you mean `time.end`?"));
    EXPECT_TRUE(Contains(ErrorOf(kMinimal, {"probe.1.positon=[0,0]"}),
                         "did you mean `probe[1].position`?"));
}

TEST(CaseOverrides, TableIsNotAKey) {
    EXPECT_TRUE(Contains(ErrorOf(kMinimal, {"time=2"}),
                         "--set time=2: time: is a table, not a key; set one of its keys: end, "));
}

TEST(CaseOverrides, BlockIndexMustExist) {
    EXPECT_TRUE(Contains(ErrorOf(kMinimal, {"fluid.3.density=1000"}),
                         "--set fluid.3.density=1000: fluid[3].density: block index 3 is out of "
                         "range: the case has 1 [[fluid]] block(s)"));
    EXPECT_TRUE(Contains(ErrorOf(kMinimal, {"fluid.density=1000"}), "need a block index"));
}

TEST(CaseOverrides, MalformedOverride) {
    EXPECT_TRUE(Contains(ErrorOf(kMinimal, {"time.end"}), "--set time.end: expected KEY=VALUE"));
}

TEST(CaseResolved, RoundTripIsExact) {
    const std::string text = kMinimal +
                             "[particles]\nspacing = 0.1\n[water]\nviscosity = 1.0e-6\n"
                             "[scheme]\nds_threshold = 0.3\nhl_kappa = \"unnormalised\"\n"
                             "[domain]\nlower = [-0.1, -0.2]\nupper = [3.3, 1.7]\n";
    const Case first = LoadCaseString(text, "t.toml");
    const std::string resolved = ResolvedToml(first);
    const Case second = LoadCaseString(resolved, "resolved.toml");
    EXPECT_EQ(ResolvedToml(second), resolved);

    EXPECT_EQ(second.sim.particles.spacing, Real(0.1));
    EXPECT_EQ(second.sim.fluid.nu, Real(1.0e-6));
    EXPECT_EQ(second.sim.scheme.dsThreshold, Real(0.3));
    EXPECT_EQ(second.sim.fluid.gravity, V(0.0, -9.81));
    EXPECT_EQ(second.sim.domain.lower, V(-0.1, -0.2));
    EXPECT_EQ(second.sim.scheme.hlKappa, HlKappa::Unnormalised);
    EXPECT_EQ(second.name, "tiny");
    EXPECT_EQ(second.sim.fluidBlocks[0].density, Real(1000.0));
    EXPECT_EQ(second.sim.probes[1].name, "p_wall");
    EXPECT_TRUE(Contains(resolved, "spacing = 0.1  # m\n"));
    EXPECT_TRUE(Contains(resolved, "cfl = 0.1\n"));
    EXPECT_TRUE(Contains(resolved, "density = 1000.0  # kg/m^3\n"));
}

TEST(CaseResolved, EveryKeyIsWritten) {
    // A current_front probe, so that its kind-specific keys are written too.
    // A deposit probe and a slope tank for theirs, a grain-size class for the class keys.
    const std::string resolved = ResolvedToml(LoadCaseString(
        std::string(kMinimal) + "\n[slope_tank]\nwater_depth = 0.3\n[[probe]]\nkind = "
                                "\"current_front\"\n[[probe]]\nkind = \"deposit\"\n"
                                "[[sediment.class]]\nd = 1e-4\nfraction = 1.0\nrho_s = 2650.0\n"
                                "[[inlet]]\npoints = [[0.8, 0.3], [0.8, 0.2]]\nflux = 0.001\n"
                                "stop = 0.4\n[[outlet]]\npoints = [[1.0, 0.0], [1.0, 0.2]]\n",
        "t.toml",
        // The minimal case's wall away from the slope tank, whose water it would cover.
        {"wall.0.points=[[-2.0, 1.0], [-2.0, 0.0]]"}));
    for (const KeyDoc& key : CaseKeys()) {
        const std::string leaf = key.path.substr(key.path.find_last_of('.') + 1);
        EXPECT_TRUE(Contains(resolved, leaf)) << key.path;
    }
    // The automatic domain is written as a comment and reads back as automatic.
    EXPECT_TRUE(Contains(resolved, "# lower: not given"));
    EXPECT_TRUE(LoadCaseString(resolved, "r.toml").sim.domain.automatic);
}

TEST(CaseResolved, OddValuesRoundTrip) {
    // A spacing of 17 significant digits (3 * 0.01), small enough for the block to keep
    // particles (0.30000000000000004 left the 0.2 m high block none, now refused).
    ASSERT_NE(0.030000000000000002, 0.03);
    const Case first =
        LoadCaseString(kMinimal, "t.toml",
                       {"time.end=1e-3", "particles.spacing=0.030000000000000002",
                        "output.field_every=1e22", "name=\"a \\\"quoted\\\"\\tname\""});
    const std::string resolved = ResolvedToml(first);
    const Case second = LoadCaseString(resolved, "r.toml");
    EXPECT_EQ(second.sim.time.end, Real(1e-3));
    EXPECT_EQ(second.sim.particles.spacing, Real(0.030000000000000002));
    EXPECT_EQ(second.output.fieldEvery, Real(1e22));
    EXPECT_EQ(second.name, "a \"quoted\"\tname");
    EXPECT_EQ(ResolvedToml(second), resolved);
}

TEST(CaseKeysDoc, PathsAreUniqueAndDocumented) {
    const auto keys = CaseKeys();
    EXPECT_GT(keys.size(), 40u);
    std::set<std::string> seen;
    for (const KeyDoc& key : keys) {
        EXPECT_TRUE(seen.insert(key.path).second) << key.path;
        EXPECT_FALSE(key.type.empty()) << key.path;
        EXPECT_FALSE(key.defaultValue.empty()) << key.path;
        EXPECT_FALSE(key.description.empty()) << key.path;
    }
    EXPECT_TRUE(seen.count("time.cfl"));
    EXPECT_TRUE(seen.count("fluid[].box"));
    EXPECT_TRUE(seen.count("probe[].band"));
}

std::string ReadReadme() {
    std::ifstream in(std::string(NIGORI_SOURCE_DIR) + "/cases/README.md");
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

TEST(CaseKeysDoc, ReadmeDocumentsEveryKey) {
    const std::string readme = ReadReadme();
    ASSERT_FALSE(readme.empty()) << "cannot read cases/README.md";
    for (const KeyDoc& key : CaseKeys()) {
        EXPECT_TRUE(Contains(readme, "| `" + key.path + "` |"))
            << key.path << " is not documented in cases/README.md";
    }
}

// Each key's row says what the key's definition says: its allowed values and its
// description (a probe kind added to the definition but not to the table went unnoticed).
TEST(CaseKeysDoc, ReadmeRowsMatchTheKeyDefinitions) {
    const std::string readme = ReadReadme();
    const auto escape = [](std::string t) {
        for (std::size_t at = 0; (at = t.find('|', at)) != std::string::npos; at += 2)
            t.insert(at, "\\");
        return t;
    };
    for (const KeyDoc& key : CaseKeys()) {
        const auto at = readme.find("| `" + key.path + "` |");
        if (at == std::string::npos) continue;  // ReadmeDocumentsEveryKey reports it
        const std::string row = readme.substr(at, readme.find('\n', at) - at);
        EXPECT_TRUE(
            Contains(row, "| " + escape(key.allowed) + " | " + escape(key.description) + " |"))
            << key.path << ": the row\n  " << row << "\nshould end\n  | " << escape(key.allowed)
            << " | " << escape(key.description) << " |";
    }
}

TEST(CaseKeysDoc, ReadmeExampleLoads) {
    const std::string readme = ReadReadme();
    const auto begin = readme.find("```toml\n");
    ASSERT_NE(begin, std::string::npos) << "no ```toml example in cases/README.md";
    const auto end = readme.find("```\n", begin + 8);
    ASSERT_NE(end, std::string::npos);
    const Case c = LoadCaseString(readme.substr(begin + 8, end - begin - 8), "dam_break.toml");
    EXPECT_EQ(c.name, "dam_break");
    EXPECT_EQ(c.sim.walls.size(), 1u);
    EXPECT_EQ(c.sim.probes.size(), 2u);
}

}  // namespace
}  // namespace nigori

namespace nigori {
namespace {

// Keys under a subtable ([sediment.pickup] / sediment.pickup.KEY) in files and in --set.
TEST(CaseLoader, NestedSedimentKeys) {
    const std::string turbid = kMinimal +
                               "\n[sediment]\nmodel = \"model_2\"\n\n[sediment.pickup]\n"
                               "enabled = true\ntau_c = 0.067\n";
    const Case c = LoadCaseString(turbid, "t.toml");
    EXPECT_EQ(c.sim.sediment.model, SettlingModelKind::Model2);
    EXPECT_TRUE(c.sim.sediment.pickup.enabled);
    EXPECT_EQ(c.sim.sediment.pickup.tauC, Real(0.067));
    // Dotted keys inside [sediment] mean the same.
    const Case d = LoadCaseString(kMinimal + "\n[sediment]\npickup.enabled = true\n", "t.toml");
    EXPECT_TRUE(d.sim.sediment.pickup.enabled);
    // --set reaches them, with the same validation.
    const Case e = LoadCaseString(kMinimal, "t.toml", {"sediment.pickup.tau_c=0.04"});
    EXPECT_EQ(e.sim.sediment.pickup.tauC, Real(0.04));
    EXPECT_TRUE(Contains(ErrorOf(kMinimal, {"sediment.pickup.tau_c=-1"}), "out of range"));
    EXPECT_TRUE(Contains(ErrorOf(kMinimal + "\n[sediment.pickup]\ntau_cc = 0.05\n"),
                         "sediment.pickup.tau_cc: unknown key; did you mean "
                         "`sediment.pickup.tau_c`?"));
    // The resolved case round-trips.
    const std::string resolved = ResolvedToml(c);
    EXPECT_EQ(ResolvedToml(LoadCaseString(resolved, "r.toml")), resolved);
    // Turbid blocks and the current_front probe.
    const Case f =
        LoadCaseString(kMinimal +
                           "\n[[fluid]]\nbox = [0.5, 0.0, 0.6, 0.1]\nconcentration = 0.1351\n"
                           "\n[[probe]]\nkind = \"current_front\"\nthreshold = 0.02\n",
                       "t.toml");
    EXPECT_EQ(f.sim.fluidBlocks[1].concentration, Real(0.1351));
    EXPECT_EQ(f.sim.probes[2].kind, ProbeKind::CurrentFront);
    EXPECT_EQ(f.sim.probes[2].name, "current_front_x");
    EXPECT_EQ(f.sim.probes[2].threshold, Real(0.02));
    EXPECT_TRUE(Contains(ErrorOf(kMinimal + "\n[[fluid]]\nbox = [0.5, 0.0, 0.6, 0.1]\n"
                                            "concentration = 1.5\n"),
                         "fluid[1].concentration"));
    EXPECT_TRUE(Contains(ErrorOf(kMinimal + "\n[sediment]\nmodel = \"model_3\"\n"), "\"model_1\""));
}

}  // namespace
}  // namespace nigori

namespace nigori {
namespace {

const std::string kSlopeTank = R"(schema_version = 1
name = "tank"
[particles]
spacing = 0.01
[sediment]
rho_s = 3220.0
[slope_tank]
release_volume = 0.00667
release_density = 1300.0
[[probe]]
kind = "current_front"
)";

TEST(SlopeTank, MakesTheWallsFluidAndDepositProbes) {
    const Case c = LoadCaseString(kSlopeTank, "tank.toml");
    ASSERT_TRUE(c.slopeTank.enabled);
    ASSERT_EQ(c.sim.fluidBlocks.size(), 2u);
    ASSERT_EQ(c.sim.walls.size(), 1u);
    const FluidBlock& release = c.sim.fluidBlocks[0];
    EXPECT_EQ(release.name, "release");
    EXPECT_EQ(release.limit, 67);  // round(0.00667 / 0.01^2)
    // release_fill = "mass": the grains are exactly 0.00667 C0 rho_s.
    const double c0 = 300.0 / 2220.0;
    EXPECT_NEAR(release.concentration * release.limit * 1e-4 * 3220.0, 0.00667 * c0 * 3220.0,
                1e-12);
    // The wall: back wall, slope, toe at water_depth / tan(20 deg), floor, end wall.
    const auto& pts = c.sim.walls[0].points;
    ASSERT_EQ(pts.size(), 5u);
    EXPECT_NEAR(pts[2].x(), 0.25 / std::tan(20 * std::acos(-1.0) / 180), 1e-12);
    EXPECT_NEAR(pts[2].y(), -0.25, 1e-12);
    EXPECT_NEAR(pts[1].x(), -0.4 * std::cos(20 * std::acos(-1.0) / 180), 1e-12);
    ASSERT_EQ(c.sim.probes.size(), 3u);
    EXPECT_EQ(c.sim.probes[1].name, "slope_deposit_mass");
    EXPECT_EQ(c.sim.probes[2].name, "floor_deposit_mass");
    EXPECT_EQ(c.sim.probes[2].xRange.x(), pts[2].x());
    // "concentration" keeps C0 instead.
    const Case k =
        LoadCaseString(kSlopeTank, "tank.toml", {"slope_tank.release_fill=concentration"});
    EXPECT_NEAR(k.sim.fluidBlocks[0].concentration, c0, 1e-15);
}

TEST(SlopeTank, ResolvedFormRoundTripsWithoutTheGeneratedBlocks) {
    const Case c = LoadCaseString(kSlopeTank, "tank.toml", {"slope_tank.slope_angle=26"});
    const std::string resolved = ResolvedToml(c);
    EXPECT_TRUE(Contains(resolved, "slope_angle = 26.0"));
    EXPECT_FALSE(Contains(resolved, "[[fluid]]"));
    EXPECT_FALSE(Contains(resolved, "[[wall]]"));
    const Case back = LoadCaseString(resolved, "r.toml");
    EXPECT_EQ(ResolvedToml(back), resolved);
    EXPECT_EQ(back.sim.fluidBlocks.size(), 2u);
    EXPECT_EQ(back.sim.walls[0].points, c.sim.walls[0].points);
    EXPECT_TRUE(DiffCases(c, back).empty());
    // A case without the table says so in one line and keeps it off.
    const std::string plain = ResolvedToml(LoadCaseString(kMinimal, "t.toml"));
    EXPECT_TRUE(Contains(plain, "# [slope_tank]: not given"));
    EXPECT_FALSE(LoadCaseString(plain, "p.toml").slopeTank.enabled);
}

TEST(SlopeTank, GeometryKeysDescribeTheState) {
    const Case a = LoadCaseString(kSlopeTank, "tank.toml");
    const Case b = LoadCaseString(kSlopeTank, "tank.toml", {"slope_tank.water_depth=0.3"});
    const auto changes = DiffCases(a, b);
    ASSERT_EQ(changes.size(), 1u);
    EXPECT_EQ(changes[0].path, "slope_tank.water_depth");
    EXPECT_TRUE(changes[0].describesState);
}

TEST(SlopeTank, BadGeometrySaysWhatToChange) {
    std::string m = ErrorOf(kSlopeTank, {"slope_tank.release_length=0.5"});
    EXPECT_TRUE(Contains(m, "slope_tank: the release box reaches past the shoreline")) << m;
    m = ErrorOf(kSlopeTank, {"slope_tank.tank_length=0.5"});
    EXPECT_TRUE(Contains(m, "tank_length 0.5 m leaves no floor")) << m;
    m = ErrorOf(kSlopeTank, {"slope_tank.release_density=900"});
    EXPECT_TRUE(Contains(m, "must lie between water.density")) << m;
    m = ErrorOf(kSlopeTank, {"slope_tank.gate=\"lift\""});
    EXPECT_TRUE(Contains(m, "instant")) << m;
    m = ErrorOf(kSlopeTank, {"slope_tank.slope_angle=95"});
    EXPECT_TRUE(Contains(m, "slope_angle")) << m;
}

}  // namespace
// Found by the case-file fuzzer: diagnostics.deposit_bin_width = 1e-300 passed (>= 0), and
// deposit.csv's writer then looped until std::bad_alloc. A bin is 0 or at least a spacing.
TEST(CaseLoader, ADepositBinNarrowerThanAParticleIsRefused) {
    const std::string text = kMinimal + "[particles]\nspacing = 0.01\n[diagnostics]\n";
    for (const std::string width : {"1e-300", "5e-324", "0.005"}) {
        const std::string e = ErrorOf(text + "deposit_bin_width = " + width + "\n");
        EXPECT_TRUE(Contains(e, "test.toml:")) << e;
        EXPECT_TRUE(Contains(e, ": diagnostics.deposit_bin_width: ")) << e;
        EXPECT_TRUE(Contains(e, "particles.spacing")) << e;
    }
    EXPECT_EQ(ErrorOf(text + "deposit_bin_width = 0.0\n"), "");
    EXPECT_EQ(ErrorOf(text + "deposit_bin_width = 0.01\n"), "");
}

}  // namespace nigori

#pragma once
/// A loaded case: the simulation settings plus what the run driver needs (output).
#include <string>

#include "core/settings.h"

namespace nigori {

struct OutputSettings {
    std::string dir;               ///< output directory; empty means "from -o"
    Real fieldEvery = 0.05;        ///< s, HDF5 field output interval (0 = only first and last)
    Real diagnosticsEvery = 0.01;  ///< s, diagnostics.csv row interval
    /// s of simulated time between checkpoints (OUT/checkpoints); 0 = only at the end and on
    /// SIGINT/SIGTERM. Checkpoints are taken after the step that reaches the time (they never
    /// shorten a step, so this setting does not change the trajectory).
    Real checkpointEvery = 0.5;
    Real checkpointWallMinutes = 0;  ///< min of wall time between checkpoints; 0 = off
    int checkpointKeep = 0;          ///< keep only the newest this many checkpoints; 0 = all
    Real frameEvery = 0;             ///< s, PNG frame interval (OUT/frames); 0 = no frames
    std::string frameField = "concentration";  ///< registry field the frames show
    int frameWidth = 1600;                     ///< px, frame size (key output.frame_size "WxH")
    int frameHeight = 600;                     ///< px
    bool frameRangeAutomatic = true;  ///< colour range chosen by the renderer (see cases/README)
    Vec2 frameRange{0, 1};            ///< colour-bar range [lo, hi] unless automatic
    /// m, OUT/deposit.csv: the deposit summed over bins of this width along x (bin centres
    /// at (k + 1/2) width); 0: one row per wall particle.
    Real depositBinWidth = 0;
};

/// How the release box of a slope tank is filled.
enum class ReleaseFill {
    /// C is set so that the released grain mass is exactly release_volume * C0 * rho_s
    /// (C0 from release_density); the particle volume is release_volume to within d0^2 / 2.
    Mass,
    /// C = C0 exactly; the grain mass follows the particle volume.
    Concentration
};

/// [slope_tank]: the geometry of a release down a slope into a tank (turbidity.md §4.3, the
/// McLeod et al. 1999 experiment), from which the loader makes the walls, the two fluid
/// blocks and two deposit probes. x = 0 is the initial shoreline (where the slope meets the
/// still-water surface y = 0), x > 0 offshore; the floor is at y = -water_depth.
struct SlopeTankSettings {
    bool enabled = false;              ///< a [slope_tank] key was given
    Real slopeAngle = 20;              ///< deg, slope to the horizontal
    Real slopeLengthAboveWater = 0.4;  ///< m, along the slope, shoreline to the back wall
    Real releaseLength = 0.1;          ///< m, horizontal length of the release box
    Real releaseVolume = 0.00667;      ///< m^3 per metre width of turbid water
    Real releaseDensity = 1300;        ///< kg/m^3, turbid-water (mixture) density
    ReleaseFill releaseFill = ReleaseFill::Mass;
    Real waterDepth = 0.25;        ///< m, still-water depth over the floor
    Real tankLength = 3.2;         ///< m, shoreline to the end wall
    Real freeboard = 0.15;         ///< m, end wall above the still-water surface
    std::string gate = "instant";  ///< gate removal: "instant" (at t = 0)

    Real Tan() const;
    /// m, x of the slope toe (where the slope meets the floor).
    Real ToeX() const;
    /// m, x of the back wall of the release box.
    Real BackX() const;
};

/// Blocks the loader made (from [slope_tank]); they come last and are not written back.
struct GeneratedBlocks {
    std::size_t fluid = 0, walls = 0, probes = 0;
};

/// Frame sizes "WxH" accept 16..16384 px on each side.
constexpr int MinFrameSize = 16, MaxFrameSize = 16384;

/// Parses a frame size "WxH" (e.g. "1600x600"); false unless both are integers in
/// [MinFrameSize, MaxFrameSize].
bool ParseFrameSize(const std::string& text, int& width, int& height);

struct Case {
    std::string name;        ///< case name (default: file stem)
    std::string sourcePath;  ///< file it came from ("<string>" when parsed from text)
    SimulationSettings sim;
    OutputSettings output;
    SlopeTankSettings slopeTank;
    GeneratedBlocks generated;
};

}  // namespace nigori

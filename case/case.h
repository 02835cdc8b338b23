#pragma once
/// A loaded case: the simulation settings plus what the run driver needs (output). As in
/// core/settings.h, a field set by a case key names the key and its unit; the key registry
/// (case/keys/, cases/README.md) holds its description.
#include <string>

#include "core/settings.h"

namespace nigori {

struct OutputSettings {
    std::string dir;               ///< case key output.dir
    Real fieldEvery = 0.05;        ///< s; case key output.field_every
    Real diagnosticsEvery = 0.01;  ///< s; case key output.diagnostics_every
    /// s; case key output.checkpoint_every. Checkpoints never shorten a step, so this setting
    /// does not change the trajectory.
    Real checkpointEvery = 0.5;
    Real checkpointWallMinutes = 0;            ///< min; case key output.checkpoint_wall_minutes
    int checkpointKeep = 0;                    ///< case key output.checkpoint_keep
    Real frameEvery = 0;                       ///< s; case key output.frame_every
    std::string frameField = "concentration";  ///< case key output.frame_field
    int frameWidth = 1600;                     ///< px; case key output.frame_size ("WxH")
    int frameHeight = 600;                     ///< px; case key output.frame_size
    bool frameRangeAutomatic = true;           ///< output.frame_range not given
    Vec2 frameRange{0, 1};                     ///< case key output.frame_range, unless automatic
    Real depositBinWidth = 0;                  ///< m; case key diagnostics.deposit_bin_width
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
    Real slopeAngle = 20;              ///< deg; case key slope_tank.slope_angle
    Real slopeLengthAboveWater = 0.4;  ///< m; case key slope_tank.slope_length_above_water
    Real releaseLength = 0.1;          ///< m; case key slope_tank.release_length
    Real releaseVolume = 0.00667;      ///< m^3/m; case key slope_tank.release_volume
    Real releaseDensity = 1300;        ///< kg/m^3; case key slope_tank.release_density
    ReleaseFill releaseFill = ReleaseFill::Mass;  ///< case key slope_tank.release_fill
    Real waterDepth = 0.25;                       ///< m; case key slope_tank.water_depth
    Real tankLength = 3.2;                        ///< m; case key slope_tank.tank_length
    Real freeboard = 0.15;                        ///< m; case key slope_tank.freeboard
    std::string gate = "instant";                 ///< case key slope_tank.gate

    Real Tan() const;
    /// m, x of the slope toe (where the slope meets the floor).
    Real ToeX() const;
    /// m, x of the back wall of the release box.
    Real BackX() const;
};

/// Blocks the loader made (from [slope_tank]); they come last and are not written back.
struct GeneratedBlocks {
    std::size_t fluid = 0, walls = 0, probes = 0;
    std::size_t classes = 0;  ///< [[sediment.class]] made by sediment.distribution
};

/// Frame sizes "WxH" accept 16..16384 px on each side and at most MaxFramePixels in all: the
/// interpolated style sums the kernel into a float framebuffer of 8 bytes a pixel, and OSMesa
/// (llvmpipe) makes none over 1 GiB, so 16384x8192 is the largest full-width frame
/// (render/frame_renderer.h checks the same).
constexpr int MinFrameSize = 16, MaxFrameSize = 16384;
constexpr long long MaxFramePixels = 1LL << 27;

/// The limits in words for messages: "each 16..16384 and at most 134217728 pixels in all (the
/// largest: 16384x8192, 8192x16384 or 11585x11585)".
std::string FrameSizeLimits();

/// Parses a frame size "WxH" (e.g. "1600x600"); false unless both are integers in
/// [MinFrameSize, MaxFrameSize] and W * H <= MaxFramePixels.
bool ParseFrameSize(const std::string& text, int& width, int& height);

struct Case {
    std::string name;        ///< case key name
    std::string sourcePath;  ///< file it came from ("<string>" when parsed from text)
    SimulationSettings sim;
    OutputSettings output;
    SlopeTankSettings slopeTank;
    GeneratedBlocks generated;
};

}  // namespace nigori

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
};

}  // namespace nigori

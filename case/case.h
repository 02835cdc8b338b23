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
};

struct Case {
    std::string name;        ///< case name (default: file stem)
    std::string sourcePath;  ///< file it came from ("<string>" when parsed from text)
    SimulationSettings sim;
    OutputSettings output;
};

}  // namespace nigori

#pragma once
/// A loaded case: the simulation settings plus what the run driver needs (output).
#include <string>

#include "core/settings.h"

namespace nigori {

struct OutputSettings {
    std::string dir;               ///< output directory; empty means "from -o"
    Real fieldEvery = 0.05;        ///< s, HDF5 field output interval (0 = only first and last)
    Real diagnosticsEvery = 0.01;  ///< s, diagnostics.csv row interval
};

struct Case {
    std::string name;        ///< case name (default: file stem)
    std::string sourcePath;  ///< file it came from ("<string>" when parsed from text)
    SimulationSettings sim;
    OutputSettings output;
};

}  // namespace nigori

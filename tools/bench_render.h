#pragma once
/// nigori_bench --render: cost of headless frames by stage.
#include <string>
#include <vector>

namespace nigori {

struct RenderBenchOptions {
    std::string casePath;            ///< the dam-break case (in-run comparison)
    std::vector<std::string> sets;   ///< KEY=VALUE overrides of it
    int particles = 100000;          ///< fluid particles of the synthetic frame
    int width = 1280, height = 720;  ///< px
    int repeat = 10;                 ///< timed frames per mode (median reported)
    int stepColumns = 80;            ///< in-run comparison: dam break at ~13 k fluid
    int steps = 10;                  ///< timed steps of that dam break
};

/// Prints ms per stage (render, interpolate, readback, PNG encode) for disc and interpolated
/// frames, then the cost of one in-run frame against one time step at ~13 k particles.
int RenderBench(const RenderBenchOptions& o);

}  // namespace nigori

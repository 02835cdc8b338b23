#pragma once
/// The stratified shear layer of cases/shear_layer.toml (issue 14), shared by the default and
/// the slow suites: two layers 1 % apart in density sliding at -+0.035 m/s, every gradient
/// Richardson number above 0.8 (linearly stable), run to 10 s at a given spacing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "case/case_loader.h"
#include "core/simulation.h"
#include "tests/support/periodic_flows.h"
#include "tests/support/test_cases.h"

namespace nigori::testing {

struct ShearLayerResult {
    Real layerParticles = 0;             ///< fluid particles below the mean interface at t = 0
    Real crossed = 0;                    ///< fluid particles on the other side of it at t = 10 s
    Real thickness0 = 0, thickness = 0;  ///< m, interface thickness at t = 0 and 10 s
    Real maxV = 0;                       ///< m/s, max |v| at 10 s
};

/// m: the interface thickness 4 int cbar (1 - cbar) dy of the horizontally averaged C,
/// cbar = C / C1 in rows of height d0 (bins [k d0, (k + 1) d0), the initial rows' centres in
/// their middles). For a tanh profile of half-thickness delta it is 2 delta; it sees only
/// where the particles are (a sum over particles of C (1 - C) would be the same however they
/// were stirred).
inline Real InterfaceThickness(const ParticleArrays& p, Real d0, Real depth, Real c1) {
    const auto rows = static_cast<std::size_t>(std::lround(depth / d0));
    std::vector<double> sum(rows, 0), count(rows, 0);
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        const auto k = static_cast<std::ptrdiff_t>(std::floor(p.x[i].y() / d0));
        if (k < 0 || k >= static_cast<std::ptrdiff_t>(rows)) continue;
        sum[k] += p.c[i] / c1;
        count[k] += 1;
    }
    double t = 0;
    for (std::size_t k = 0; k < rows; ++k) {
        if (count[k] == 0) continue;
        const double c = sum[k] / count[k];
        t += 4 * c * (1 - c) * d0;
    }
    return t;
}

/// cases/shear_layer.toml at spacing d0 (m) with extra --set overrides, to t = 10 s.
inline ShearLayerResult RunShearLayer(Real d0, std::vector<std::string> overrides = {}) {
    overrides.push_back("particles.spacing=" + std::to_string(d0));
    const Case c = LoadCaseFile(CasePath("shear_layer.toml"), overrides);
    Simulation sim(c.sim);
    const ParticleArrays& p = sim.Particles();
    const Real yMid = 0.15, depth = 0.3;
    // C1, the lower layer's C: its mean well below the interface (tanh there is -1 + 1e-4).
    double cl = 0, nl = 0;
    for (std::size_t i = 0; i < p.Size(); ++i)
        if (p.Type(i) == ParticleType::Fluid && p.x[i].y() < 0.05) cl += p.c[i], nl += 1;
    const Real c1 = cl / nl;
    ShearLayerResult r;
    std::vector<std::pair<std::int32_t, bool>> below0;  // by particle id
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        below0.emplace_back(p.id[i], p.x[i].y() < yMid);
        r.layerParticles += p.x[i].y() < yMid;
    }
    std::sort(below0.begin(), below0.end());
    r.thickness0 = InterfaceThickness(p, d0, depth, c1);
    RunTo(sim, 10.0);
    for (std::size_t i = 0; i < p.Size(); ++i) {
        if (p.Type(i) != ParticleType::Fluid) continue;
        const auto at =
            std::lower_bound(below0.begin(), below0.end(), std::make_pair(p.id[i], false));
        EXPECT_TRUE(at != below0.end() && at->first == p.id[i]) << "a new fluid particle";
        if (at != below0.end() && at->first == p.id[i] && at->second != (p.x[i].y() < yMid))
            r.crossed += 1;
        r.maxV = std::max(r.maxV, std::abs(p.u[i].y()));
    }
    r.thickness = InterfaceThickness(p, d0, depth, c1);
    std::printf(
        "shear layer d0 = %g m: %.0f of %.0f particles across the mean interface (%.2f %% of a "
        "layer); interface thickness %.2f -> %.2f mm (%+.2f mm, %+.2f d0); max|v| %.2e m/s\n",
        d0, r.crossed, r.layerParticles, 100 * r.crossed / r.layerParticles, 1e3 * r.thickness0,
        1e3 * r.thickness, 1e3 * (r.thickness - r.thickness0), (r.thickness - r.thickness0) / d0,
        r.maxV);
    return r;
}

/// The checks at spacing d0: particles carried across the mean interface under 1 % of
/// a layer, and the interface thickening by less than d0.
inline void ExpectLayersSlideWithoutMixing(Real d0) {
    const ShearLayerResult r = RunShearLayer(d0);
    EXPECT_LT(r.crossed, 0.01 * r.layerParticles) << "particles carried across, of a layer";
    EXPECT_LT(r.thickness - r.thickness0, d0) << "interface thickness growth, m";
}

}  // namespace nigori::testing

#include "deposit_writer.h"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <numeric>
#include <vector>

#include "core/sediment/grain_classes.h"
#include "diagnostics_writer.h"

namespace nigori {

DepositWriter::DepositWriter(std::string p, bool append, double keepUpTo, Real bin,
                             const std::vector<std::string>& classNames)
    : path(std::move(p)), binWidth(bin), classes(classNames.size() >= 2 ? classNames.size() : 0) {
    std::string header = "time,x,y,mass_per_area";
    if (classes > 0) {
        for (const std::string& name : classNames) header += ",mass_per_area_" + name;
        header += ",d50";
    }
    // The kept rows are rewritten atomically (a temporary file renamed over it): a kill while
    // resuming no longer loses them (issue 15 item 13).
    file = DiagnosticsWriter::OpenTimeCsv(path, append, keepUpTo, header.c_str());
}

DepositWriter::~DepositWriter() {
    if (file != nullptr) std::fclose(file);
}

std::vector<std::size_t> BedParticles(const ParticleArrays& p, const Vec2& gravity) {
    const Vec2 up = -gravity.normalized();
    std::vector<std::size_t> bed;
    for (std::size_t i = 0; i < p.Size(); ++i)
        if (p.Type(i) == ParticleType::Wall && p.normal[i].dot(up) > -0.5) bed.push_back(i);
    std::stable_sort(bed.begin(), bed.end(), [&](std::size_t a, std::size_t b) {
        return p.x[a].x() < p.x[b].x() || (p.x[a].x() == p.x[b].x() && p.x[a].y() < p.x[b].y());
    });
    return bed;
}

void DepositWriter::Write(const Simulation& sim) {
    const ParticleArrays& p = sim.Particles();
    const SimulationSettings& s = sim.Settings();
    const std::vector<std::size_t> bed = BedParticles(p, s.fluid.gravity);
    const Real perArea = s.sediment.rhoS / s.particles.spacing;
    std::string block;
    if (classes > 0) {
        WriteClasses(sim, bed);
        return;
    }
    if (binWidth > 0) {
        // Bins in x order; the particles are sorted by x, so each bin is one run of them. The
        // bin index stays a Real: x / binWidth of a width of 1e-300 m overflows any integer,
        // and an index that never equals its own particle's again looped forever, growing the
        // block until std::bad_alloc (found by the case-file fuzzer).
        std::size_t a = 0;
        while (a < bed.size()) {
            const Real k = std::floor(p.x[bed[a]].x() / binWidth);
            Real mass = 0, y = 0;
            std::size_t b = a;
            for (; b < bed.size() && (b == a || std::floor(p.x[bed[b]].x() / binWidth) == k); ++b) {
                mass += s.sediment.rhoS * p.deposit[bed[b]];
                y += p.x[bed[b]].y();
            }
            block += fmt::format("{},{},{},{}\n", sim.Time(), (k + Real(0.5)) * binWidth,
                                 y / static_cast<Real>(b - a), mass / binWidth);
            a = b;
        }
    } else {
        for (const std::size_t i : bed)
            block += fmt::format("{},{},{},{}\n", sim.Time(), p.x[i].x(), p.x[i].y(),
                                 perArea * p.deposit[i]);
    }
    DiagnosticsWriter::AppendRows(file, path, block);
}

void DepositWriter::WriteClasses(const Simulation& sim, const std::vector<std::size_t>& bed) {
    const ParticleArrays& p = sim.Particles();
    const SimulationSettings& s = sim.Settings();
    const std::vector<GrainClass> grains = GrainClasses(s.sediment);
    std::vector<Real> diameters;
    for (const GrainClass& g : grains) diameters.push_back(g.d);
    std::vector<Real> mass(classes);
    std::string block;
    // One row of the particles bed[a, b), over a bed length `length` (m).
    const auto row = [&](std::size_t a, std::size_t b, Real x, Real length) {
        Real y = 0, total = 0;
        for (std::size_t k = 0; k < classes; ++k) {
            mass[k] = 0;
            for (std::size_t q = a; q < b; ++q)
                mass[k] += grains[k].rhoS * p.depositClass[k][bed[q]];
            total += mass[k];
        }
        for (std::size_t q = a; q < b; ++q) y += p.x[bed[q]].y();
        block +=
            fmt::format("{},{},{},{}", sim.Time(), x, y / static_cast<Real>(b - a), total / length);
        for (std::size_t k = 0; k < classes; ++k) block += fmt::format(",{}", mass[k] / length);
        block += fmt::format(",{}\n", MassMedianDiameter(diameters, mass));
    };
    if (binWidth > 0) {
        std::size_t a = 0;
        while (a < bed.size()) {
            const Real k = std::floor(p.x[bed[a]].x() / binWidth);
            std::size_t b = a;
            while (b < bed.size() && (b == a || std::floor(p.x[bed[b]].x() / binWidth) == k)) ++b;
            row(a, b, (k + Real(0.5)) * binWidth, binWidth);
            a = b;
        }
    } else {
        for (std::size_t q = 0; q < bed.size(); ++q)
            row(q, q + 1, p.x[bed[q]].x(), s.particles.spacing);
    }
    DiagnosticsWriter::AppendRows(file, path, block);
}

}  // namespace nigori

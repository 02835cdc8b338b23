#include "diagnostics_writer.h"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace nigori {

DiagnosticsWriter::DiagnosticsWriter(std::string filePath) : path(std::move(filePath)) {
    file = std::fopen(path.c_str(), "w");
    if (file == nullptr) {
        throw std::runtime_error(fmt::format("cannot create '{}': {}", path, std::strerror(errno)));
    }
}

DiagnosticsWriter::~DiagnosticsWriter() {
    if (file != nullptr) std::fclose(file);
}

std::string DiagnosticsWriter::Header(const Diagnostics& d) {
    std::string out =
        "time,step,dt,n_fluid,ppe_iterations,ppe_residual,max_density_error,kinetic_energy,"
        "fluid_volume,suspended_volume,deposited_volume,sediment_mass_error";
    for (const auto& [name, value] : d.probes) out += "," + name;
    return out;
}

std::string DiagnosticsWriter::Row(const Diagnostics& d) {
    // fmt's default floating-point format is the shortest string that round-trips.
    std::string out =
        fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}", d.time, d.step, d.dt, d.nFluid,
                    d.ppeIterations, d.ppeResidual, d.maxDensityError, d.kineticEnergy,
                    d.fluidVolume, d.suspendedVolume, d.depositedVolume, d.sedimentMassError);
    for (const auto& [name, value] : d.probes) out += fmt::format(",{}", value);
    return out;
}

void DiagnosticsWriter::Write(const Diagnostics& d) {
    if (!headerWritten) {
        for (const auto& [name, value] : d.probes) probeNames.push_back(name);
        const std::string header = Header(d) + "\n";
        if (std::fputs(header.c_str(), file) < 0) {
            throw std::runtime_error(
                fmt::format("cannot write '{}': {}", path, std::strerror(errno)));
        }
        headerWritten = true;
    } else {
        bool same = d.probes.size() == probeNames.size();
        for (std::size_t i = 0; same && i < probeNames.size(); ++i) {
            same = d.probes[i].first == probeNames[i];
        }
        if (!same) {
            throw std::runtime_error(
                fmt::format("'{}': a row's probes differ from the header's", path));
        }
    }
    const std::string row = Row(d) + "\n";
    if (std::fputs(row.c_str(), file) < 0 || std::fflush(file) != 0) {
        throw std::runtime_error(fmt::format("cannot write '{}': {}", path, std::strerror(errno)));
    }
}

}  // namespace nigori

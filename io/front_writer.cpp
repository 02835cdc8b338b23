#include "io/front_writer.h"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include "io/diagnostics_writer.h"

namespace nigori {

FrontWriter::FrontWriter(std::string p, bool append, double keepUpTo) : path(std::move(p)) {
    file = DiagnosticsWriter::OpenTimeCsv(path, append, keepUpTo, "time,t_f,x_front");
}

FrontWriter::~FrontWriter() {
    if (file != nullptr) std::fclose(file);
}

int FrontWriter::ProbeIndex(const SimulationSettings& s) {
    for (std::size_t k = 0; k < s.probes.size(); ++k)
        if (s.probes[k].kind == ProbeKind::CurrentFront) return static_cast<int>(k);
    return -1;
}

void FrontWriter::Write(const Simulation& sim, const Diagnostics& d) {
    Write(d, ProbeIndex(sim.Settings()), sim.Counters().frontPassTime);
}

void FrontWriter::Write(const Diagnostics& d, int k, Real passed) {
    if (k < 0 || static_cast<std::size_t>(k) >= d.probes.size()) return;
    const std::string tf = passed >= 0 ? fmt::format("{}", d.time - passed) : std::string();
    const Real x = d.probes[static_cast<std::size_t>(k)].second;
    const std::string row =
        fmt::format("{},{},{}\n", d.time, tf, std::isnan(x) ? std::string() : fmt::format("{}", x));
    DiagnosticsWriter::AppendRows(file, path, row);
}

}  // namespace nigori

#include "io/energy_writer.h"

#include <fmt/format.h>

#include <cerrno>
#include <cstring>

#include "io/diagnostics_writer.h"

namespace nigori {

EnergyWriter::EnergyWriter(std::string p, bool append, double keepUpTo) : path(std::move(p)) {
    file = DiagnosticsWriter::OpenTimeCsv(path, append, keepUpTo, Header());
}

EnergyWriter::~EnergyWriter() {
    if (file != nullptr) std::fclose(file);
}

const char* EnergyWriter::Header() {
    return "time,potential_energy,kinetic_energy,viscous_dissipation,ds_work,shifting_work,"
           "other_work,pressure_work,sediment_work,budget_error,gravity_work,budget_start,"
           "buoyant_potential_energy,buoyant_released,ds_work_buoyant,shifting_work_buoyant,"
           "other_work_buoyant,sediment_work_buoyant,buoyant_budget_error,projection_work_buoyant,"
           "buoyant_time_error";
}

std::string EnergyWriter::Row(const EnergyReport& r) {
    const EnergyCounters& b = r.budget;
    return fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}", r.time,
                       r.now.potential, r.now.kinetic, b.viscous, b.ds, b.shifting, b.other,
                       b.pressure, b.sediment, r.BudgetError(), b.gravity, b.since, r.now.buoyant,
                       double(b.buoyant0) - r.now.buoyant, b.dsBuoyant, b.shiftingBuoyant,
                       b.otherBuoyant, b.sedimentBuoyant, r.BuoyantBudgetError(),
                       b.projectionBuoyant, r.BuoyantTimeError());
}

void EnergyWriter::Write(const EnergyReport& r) {
    DiagnosticsWriter::AppendRows(file, path, Row(r) + "\n");
}

}  // namespace nigori

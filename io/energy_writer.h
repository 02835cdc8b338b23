#pragma once
/// OUT/energy.csv: the mechanical-energy budget of the lineage (issue 14 item 6,
/// core/energy_budget.h) at the diagnostics times.
#include <cstdio>
#include <string>

#include "core/energy_budget.h"

namespace nigori {

/// Writes rows under the header
/// `time,potential_energy,kinetic_energy,viscous_dissipation,ds_work,shifting_work,other_work,
/// pressure_work,sediment_work,budget_error,gravity_work,budget_start,buoyant_potential_energy,
/// buoyant_released,ds_work_buoyant,shifting_work_buoyant,other_work_buoyant,
/// sediment_work_buoyant,buoyant_budget_error,projection_work_buoyant,buoyant_time_error`: time
/// and budget_start in s, every other column in
/// J/m (per metre of span). The work columns are cumulative since budget_start (the start of the
/// lineage, or the restored state of a checkpoint older than the energy counters) and positive
/// where the term takes mechanical energy out of the flow; gravity_work is the work of gravity on
/// the velocities (positive: put into KE). budget_error = (PE0 - PE) - (KE - KE0) - viscous - ds -
/// shifting - other - sediment. The buoyant PE is that of the density differences, -sum (rho -
/// rho0) d0^2 g . x (MechanicalEnergy::buoyant), buoyant_released its release since budget_start.
/// The *_buoyant work columns are the same stages' work on KE + buoyant PE, and
/// buoyant_budget_error = buoyant_released - (KE - KE0) - viscous - the four buoyant works (the
/// Boussinesq budget of a density current, in which the rho0 part of PE does not drown the
/// release). projection_work_buoyant is the pressure correction's work on KE + buoyant PE
/// (MeasureProjectionBuoyant), measured on its own, and buoyant_time_error = buoyant_budget_error -
/// projection_work_buoyant what is left once it is booked: the time error of the move. Values are
/// written in the shortest form that reads back to the same bits; flushed
/// after every row.
class EnergyWriter {
  public:
    /// Creates (truncates) the file, or with append keeps the header and the rows with
    /// time <= keepUpTo (s) and appends after them; throws std::runtime_error if it cannot.
    EnergyWriter(std::string path, bool append, double keepUpTo);
    ~EnergyWriter();
    EnergyWriter(const EnergyWriter&) = delete;
    EnergyWriter& operator=(const EnergyWriter&) = delete;

    void Write(const EnergyReport& r);
    const std::string& Path() const { return path; }

    /// The header line (without newline).
    static const char* Header();
    /// The data line of r (without newline).
    static std::string Row(const EnergyReport& r);

  private:
    std::string path;
    std::FILE* file = nullptr;
};

}  // namespace nigori

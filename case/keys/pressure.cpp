/// [pressure]: the pressure Poisson solve and the wall pressure.
#include "case/keys/builders.h"
#include "case/keys/tables.h"

namespace nigori::casekeys {

void AddPressureKeys(std::vector<KeyDef>& keys) {
    keys.push_back(Choice<Preconditioner>(
        "pressure.preconditioner",
        "preconditioner of the pressure solve: jacobi, ic (incomplete Cholesky for CG, "
        "incomplete LU for BiCGSTAB), amg (smoothed-aggregation multigrid V-cycle) or auto "
        "(amg at every size, measured faster than jacobi from 800 particles up)",
        {{"auto", Preconditioner::Auto},
         {"jacobi", Preconditioner::Jacobi},
         {"ic", Preconditioner::IncompleteCholesky},
         {"amg", Preconditioner::Amg}},
        NIGORI_FIELD(c.sim.pressure.preconditioner)));
    // Below 1e-15 a relative residual is under double's round-off and never reached: every
    // step would run to max_iterations.
    keys.push_back(Number("pressure.tolerance", "", Interval(1e-15, true, 1, false),
                          "relative residual |b - Ap| / |b| at which CG stops",
                          NIGORI_FIELD(c.sim.pressure.tolerance)));
    keys.push_back(Integer("pressure.max_iterations", AtLeast(1), "CG iteration cap per step",
                           NIGORI_FIELD(c.sim.pressure.maxIterations)));
    keys.push_back(Flag("pressure.warm_start", "start CG from the previous pressure",
                        NIGORI_FIELD(c.sim.pressure.warmStart)));
    keys.push_back(Flag("pressure.clamp_negative", "set negative pressure to 0 after the solve",
                        NIGORI_FIELD(c.sim.pressure.clampNegative)));
    keys.push_back(Integer(
        "pressure.amg_reuse", AtLeast(1),
        "time steps one multigrid hierarchy serves (amg preconditioner): the finest level takes "
        "each step's matrix, the coarse levels are built anew after this many steps, after an "
        "output time and when the iterations grow by more than 2; 1: built every step",
        NIGORI_FIELD(c.sim.pressure.amgReuse)));
    keys.push_back(Choice<WallPressure>(
        "pressure.wall",
        "wall pressure: extrapolated from the fluid (Neumann, BiCGSTAB) or ppe_rows (wall "
        "particles are PPE unknowns, Gotoh-group practice, CG)",
        {{"extrapolated", WallPressure::Extrapolated}, {"ppe_rows", WallPressure::PpeRows}},
        NIGORI_FIELD(c.sim.pressure.wall)));
    keys.push_back(Choice<PressureSettings::WallAcceleration>(
        "pressure.wall_acceleration",
        "extrapolated walls: acceleration in p_b = <p_f + rho a . (r_b - r_f)>; full: (u*_f - "
        "u_b)/dt (the projection's predicted acceleration); normal: its wall-normal part plus "
        "the tangential part of gravity; gravity: g - a_w (Adami et al. 2012, a_w the wall's "
        "prescribed acceleration, 0 for fixed walls)",
        {{"full", PressureSettings::WallAcceleration::Full},
         {"normal", PressureSettings::WallAcceleration::Normal},
         {"gravity", PressureSettings::WallAcceleration::Gravity}},
        NIGORI_FIELD(c.sim.pressure.wallAcceleration)));
    keys.push_back(Choice<PressureSettings::ClosedSource>(
        "pressure.closed_source",
        "fluid without a free surface (closed or periodic), whose pressure is fixed by holding "
        "its highest particle at 0: mean_free removes the source's mean so that the singular "
        "PPE is solvable (every particle's row then holds, the held one's too); pinned keeps "
        "the source as assembled, so its sum passes through the held particle",
        {{"mean_free", PressureSettings::ClosedSource::MeanFree},
         {"pinned", PressureSettings::ClosedSource::Pinned}},
        NIGORI_FIELD(c.sim.pressure.closedSource)));
    keys.push_back(Choice<PressureSettings::SurfacePressure>(
        "pressure.surface_pressure",
        "Dirichlet pressure of a particle flagged free surface: zero, or half_spacing (rho "
        "max(0, -g . n) d0 / 2, the hydrostatic pressure half a spacing below the surface, n "
        "the outward normal of the particle's neighbourhood, along the wall's surface beside a "
        "wall)",
        {{"zero", PressureSettings::SurfacePressure::Zero},
         {"half_spacing", PressureSettings::SurfacePressure::HalfSpacing}},
        NIGORI_FIELD(c.sim.pressure.surfacePressure)));
}

}  // namespace nigori::casekeys

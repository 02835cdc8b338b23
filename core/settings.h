#pragma once
/// All settings of a simulation, with defaults and units, kept apart from the state.
/// The TOML case loader (case/) fills these; core never reads files.
#include <string>
#include <vector>

#include "base.h"

namespace nigori {

/// A rectangle of fluid filled with particles on the square lattice of spacing d0.
struct FluidBlock {
    std::string name;  ///< label used in messages and outputs
    Vec2 lower{0, 0};  ///< m, lower-left corner
    Vec2 upper{0, 0};  ///< m, upper-right corner
    Real density = 0;  ///< kg/m^3; 0 means fluid.rho0
};

/// A wall given as a polyline along its fluid-facing surface; wall and dummy particle layers
/// are generated behind it at (k + 1/2) d0, k = 0 (wall layer), 1..nd (dummy layers).
struct WallPolyline {
    std::string name;          ///< label used in messages
    std::vector<Vec2> points;  ///< m, vertices in order
    bool solidOnRight = true;  ///< solid lies to the right of the direction of travel
};

enum class ProbeKind { Front, Pressure };

/// A point or line measurement written as one column of diagnostics.csv.
struct ProbeSettings {
    ProbeKind kind = ProbeKind::Pressure;
    std::string name;     ///< column name in diagnostics.csv
    Vec2 position{0, 0};  ///< m; pressure: sample point; front: point on the floor
    Real band = 0;        ///< m; front: height above position.y counted as "on the
                          ///< floor" (0 means 2 d0)
};

struct ParticleSettings {
    Real spacing = 0.01;        ///< m, initial lattice spacing d0
    Real smoothingRatio = 1.2;  ///< h / d0 (Wendland C2 support r_e = 2h)
};

struct FluidSettings {
    Real rho0 = 1000.0;      ///< kg/m^3, reference density
    Real nu = 1.0e-6;        ///< m^2/s, kinematic viscosity (laminar)
    Vec2 gravity{0, -9.81};  ///< m/s^2
};

struct TimeSettings {
    Real end = 1.0;              ///< s, simulated end time
    Real cfl = 0.1;              ///< Courant number C_r: dt <= C_r d0 / max|u| (isph.md §13)
    Real maxDt = 1.0e-3;         ///< s, upper bound on dt
    Real minDt = 1.0e-8;         ///< s, a step below this stops the run
    Real viscousNumber = 0.125;  ///< dt <= this * h^2 / nu
};

/// HL normalisation kappa_HL (isph.md §7.3, uncertainty register §16.2).
enum class HlKappa {
    Consistent,   ///< kappa = 1/2: continuum-consistent with the SPH divergence
    Unnormalised  ///< kappa = 1: raw W'' - W'/r weight
};

/// The five enhancements of ISPH-HS-HL-ECS-GC-DS; each can be switched off to compare
/// with the plain scheme.
struct SchemeSettings {
    bool hs = true;   ///< higher-order source (else density-invariant Shao-Lo)
    bool ecs = true;  ///< error-compensating source terms
    bool hl = true;   ///< higher-order Laplacian (else Brookshaw/Shao-Lo Laplacian)
    bool gc = true;   ///< gradient correction of the pressure gradient
    bool ds = true;   ///< dynamic stabilisation
    HlKappa hlKappa = HlKappa::Consistent;
    Real dsCoefficient = 0;  ///< C_DS; 0 means 1 / n0w (MPS weight reference, §10.3)
    Real dsThreshold = 0;    ///< d_DS / d0; 0 means 1 - cfl (§10.2)
    /// gamma of an added density-invariance term gamma (n* - n0) / (n0 dt^2) in the PPE source
    /// of fluid rows (Asai et al. 2012 style relaxation; 0 = off, the paper's pure HS+ECS).
    Real densityRelaxation = 0.05;
};

/// How wall pressure enters the PPE.
enum class WallPressure {
    /// Wall and dummy pressures are extrapolated from the fluid (Adami et al. 2012 with the
    /// projection's predicted acceleration u*/dt in place of g - a_w); the HS source then
    /// counts fluid neighbours only. Exact for hydrostatics; non-symmetric PPE (BiCGSTAB).
    Extrapolated,
    /// Wall particles are PPE unknowns with their own HS rows and dummies only complete the
    /// number density (Gotoh-group MPS/ISPH practice, isph.md §3.1); symmetric PPE (CG).
    PpeRows
};

struct FreeSurfaceSettings {
    Real beta = 0.97;       ///< Dirichlet if n* < beta n0 (isph.md §4.1)
    int minNeighbours = 4;  ///< fewer non-dummy neighbours inside r_e -> Dirichlet
};

enum class Preconditioner {
    Jacobi,              ///< diagonal
    IncompleteCholesky,  ///< IC (CG) or ILUT (BiCGSTAB), factorised every step
    Amg,                 ///< smoothed-aggregation multigrid V-cycle (amg_preconditioner.h)
    Auto                 ///< Amg from AutoAmgRows unknowns up, Jacobi below (cheaper there)
};

/// Unknowns from which Preconditioner::Auto picks the multigrid V-cycle.
constexpr int AutoAmgRows = 6000;

struct PressureSettings {
    Preconditioner preconditioner = Preconditioner::Auto;
    Real tolerance = 1.0e-8;     ///< relative residual |b - Ap| / |b|
    int maxIterations = 2000;    ///< CG iteration cap per step
    bool warmStart = true;       ///< start CG from the previous pressure
    bool clampNegative = false;  ///< set p < 0 to 0 after the solve (tensile guard)
    WallPressure wall = WallPressure::Extrapolated;
    /// Extrapolated walls: acceleration a_f in p_b = <p_f + rho_f a_f . (r_b - r_f)>.
    /// Full: (u*_f - u_b)/dt as a whole vector (Adami's form with the projection
    /// acceleration); Normal: its wall-normal part plus the tangential part of g.
    enum class WallAcceleration { Full, Normal } wallAcceleration = WallAcceleration::Full;
};

/// Bounds of the computational domain; fluid particles that leave it are retired.
struct DomainSettings {
    bool automatic = true;  ///< derive from the geometry (bounding box + margin)
    Vec2 lower{0, 0};       ///< m
    Vec2 upper{0, 0};       ///< m
};

struct SimulationSettings {
    ParticleSettings particles;
    FluidSettings fluid;
    TimeSettings time;
    SchemeSettings scheme;
    FreeSurfaceSettings freeSurface;
    PressureSettings pressure;
    DomainSettings domain;
    std::vector<FluidBlock> fluidBlocks;
    std::vector<WallPolyline> walls;
    std::vector<ProbeSettings> probes;
};

}  // namespace nigori

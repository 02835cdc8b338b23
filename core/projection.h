#pragma once
/// The projection of the ISPH-HS-HL-ECS-GC step (isph.md §14 steps 3-9): level-n number
/// density and HS rate, prediction u*, r* (viscosity, gravity, eddy stress), wall density,
/// free surface at r*, PPE assembly and solve, wall-pressure extrapolation and the GC
/// velocity correction. Owns its scratch; writes only particle i's own entries.
///
/// Walls (pressure.wall): "extrapolated" (default) gives wall and dummy particles a pressure
/// that is an affine function of the fluid pressures (Adami et al. 2012 with the projection
/// acceleration); it is folded into the fluid PPE rows (non-symmetric, BiCGSTAB), wall and
/// dummy particles then take part in the Laplacian and the gradient, and the HS source counts
/// fluid neighbours only. "ppe_rows" makes wall particles PPE unknowns with their own HS rows
/// and leaves dummies in n and dn/dt only (isph.md §3.1; symmetric, CG). Viscosity sees the
/// fluid and the boundary particles of no-slip walls (wall[].slip) with Adami's ghost
/// velocities (scheme.wall_velocity).
///
/// Variable density: the PPE is div(1/rho grad p) = div(u*)/dt with 2/(rho_i + rho_j) in the
/// pair weight (isph.md §7.3); number density, not rho, drives HS/ECS/free surface.
#include <memory>
#include <utility>
#include <vector>

#include "lattice.h"
#include "stage_context.h"

namespace nigori {

class PressureSolver;  // pressure_solver.h

/// The Krylov solver's verdict on one PPE solve.
struct PpeReport {
    int iterations = 0;
    Real residual = 0;  ///< relative residual |b - Ap| / |b|
    bool converged = true;
};

class Projection {
  public:
    Projection();
    ~Projection();
    Projection(const Projection&) = delete;
    Projection& operator=(const Projection&) = delete;

    /// Level n: number density into p.n and the HS rate (Dn/Dt)^n for the ECS terms.
    void MeasureLevelN(const StageContext& ctx, ParticleArrays& p);
    /// u* = u^n + dt (g + nu lap u) (+ the k-epsilon stress when turbulent), r* = r^n + dt u*;
    /// wall density; free surface at r* (into p.surface).
    void Predict(const StageContext& ctx, const LatticeReference& lat, ParticleArrays& p, Real dt,
                 bool turbulent);
    /// PPE rows of the non-surface fluid (and, ppe_rows, wall) particles: HL matrix and
    /// HS + ECS source (isph.md §6.2, §7.4); Dirichlet particles get p = 0.
    void Assemble(const StageContext& ctx, const LatticeReference& lat, ParticleArrays& p, Real dt);
    /// Solve the assembled PPE (warm start from p.p), write p.p (clamped if asked) and the
    /// extrapolated wall and dummy pressures.
    /// The multigrid hierarchy of the last solve is kept for this one (its rows mapped
    /// through the particles) unless `rebuild` is set (PressureSolver::Solve).
    PpeReport Solve(const SimulationSettings& s, ParticleArrays& p, bool rebuild = true);
    /// Whether the next Solve() builds its preconditioner anew whatever `rebuild` says.
    bool PreconditionerDue(const SimulationSettings& s) const;
    /// u^{n+1} = u* - dt <(1/rho) grad p> (GC, isph.md §9.3), r^{n+1} = r* + dt (u^{n+1} - u*).
    void Correct(const StageContext& ctx, ParticleArrays& p, Real dt);

    /// m^2/s, wall-function viscosity of wall-adjacent fluid particles (0 where it does not
    /// apply): the turbulence model writes it, the eddy stress of Predict reads it.
    std::vector<Real>& WallViscosity() { return nuWall; }
    /// m, r* of the last Predict (the pre-correction positions DS pushes pairs along).
    const std::vector<Vec2>& PredictedPositions() const { return xStar; }
    /// m/s, u* of the last Predict.
    const std::vector<Vec2>& PredictedVelocities() const { return uStar; }
    /// m/s^2, the interface viscosity's acceleration in u* of the last Predict (empty where it
    /// did not act: scheme.interface_viscosity = 0 or one density everywhere).
    const std::vector<Vec2>& InterfaceAcceleration() const { return interfaceAccel; }
    /// 1/m^2, n* at r* of the last Predict (fluid and wall particles).
    const std::vector<Real>& PredictedNumberDensity() const { return nStar; }
    /// kg/m^3, the PPE's density: fluid rho; walls and dummies that of their nearest fluid
    /// particle (scheme.pair_density = "path") or the Shepard average of theirs ("mean").
    const std::vector<Real>& MixtureDensity() const { return rhoMix; }
    /// kg/m^3: the density of particle i and its neighbour j, entry q of ctx.grid's list
    /// (scheme.pair_density), as the last Predict left it.
    Real PairRho(std::int32_t i, std::int32_t j, std::int64_t q) const {
        return pairRho.empty() ? (rhoMix[i] + rhoMix[j]) / 2 : pairRho[static_cast<std::size_t>(q)];
    }

  private:
    /// Constants of one assembly.
    struct PpeConstants {
        Real v0, kappa, re, invN0, n0, relax;
        Real densityTau;  ///< s, tau of scheme.density_time (FeedbackTimeScale; dt for Step)
        bool hl, extrapolate, hs, ecs;
        /// pressure.surface_pressure = half_spacing: a particle without a row holds a known
        /// pressure in p.p (SetSurfacePressure), not 0
        bool dirichlet = false;
    };
    void BuildViscousPartners(const StageContext& ctx, const ParticleArrays& p);
    void PredictVelocity(const StageContext& ctx, const LatticeReference& lat,
                         const ParticleArrays& p, Real dt);
    void AddInterfaceViscosity(const StageContext& ctx, const ParticleArrays& p, Real dt);
    void AddTurbulentStress(const StageContext& ctx, const ParticleArrays& p, Real dt);
    void UpdateWallDensity(const StageContext& ctx, const ParticleArrays& p);
    void DetectFreeSurface(const StageContext& ctx, const LatticeReference& lat, ParticleArrays& p);
    void NumberRows(bool extrapolate, bool meanFree, ParticleArrays& p);
    void SetSurfacePressure(const StageContext& ctx, ParticleArrays& p);
    void BuildBoundaryExtrapolation(const StageContext& ctx, const ParticleArrays& p, Real dt);
    /// Matrix row r into e (sorted, repeated columns merged) and its right-hand side.
    void AssembleRow(const StageContext& ctx, const PpeConstants& k, const ParticleArrays& p,
                     Real dt, int r, std::vector<std::pair<int, Real>>& e);
    void FillSolver(const ParticleArrays& p);
    void SolveRelaxation(const SimulationSettings& s, const ParticleArrays& p, PpeReport& report);
    void ExtrapolateBoundary(const ParticleArrays& p, std::vector<Real>& f, bool affine) const;
    /// pairRho for this step: left empty with PairDensity::Mean or where every particle has
    /// one density (then every pair's path density is that density).
    void BuildPairDensity(const StageContext& ctx, const ParticleArrays& p);
    /// kg/m^3: the average along the segment r*_i -> r*_j of the nearest-particle density
    /// field (PairDensity::Path).
    Real PathDensity(const StageContext& ctx, const ParticleArrays& p, std::int32_t i,
                     std::int32_t j) const;
    /// A particle's neighbours as the path walk reads them: positions relative to it.
    struct PathEntry {
        Vec2 c;    ///< m, r*_k - r*_i
        Real c2;   ///< m^2, |c|^2
        Real rho;  ///< kg/m^3, rhoMix[k]
        std::int32_t k;
    };
    struct PathRow {
        std::int32_t centre = -1;  ///< i
        Real rhoCentre = 0;        ///< kg/m^3
        std::vector<PathEntry> entries;
    };
    void GatherPathRow(const StageContext& ctx, const ParticleArrays& p, std::int32_t i,
                       PathRow& row) const;
    /// kg/m^3: the path density from row.centre to its neighbour at d (m) from it.
    static Real WalkPath(const PathRow& row, const Vec2& d);
    /// 1 (of the segment): bisector crossings this close are one corner of several cells.
    static constexpr Real PathTieTolerance = 1e-9;

    std::unique_ptr<PressureSolver> solver;
    std::vector<Vec2> xStar, uStar;            ///< m, m/s: predicted positions and velocities
    std::vector<Real> nStar;                   ///< 1/m^2, number density at r*
    std::vector<Real> rateN, rateStar;         ///< 1/(m^2 s), HS rate at level n and at r*
    std::vector<Real> rhoMix;                  ///< kg/m^3, PPE particle density
    std::vector<Real> pairRho;                 ///< kg/m^3 per neighbour entry, see PairRho
    std::vector<Real> nuWall;                  ///< m^2/s, see WallViscosity()
    std::vector<Real> nuInterface;             ///< m^2/s, nu_I (AddInterfaceViscosity)
    std::vector<Vec2> interfaceAccel;          ///< m/s^2, see InterfaceAcceleration()
    std::vector<Vec2> uViscous;                ///< m/s, velocities of the viscous term
    std::vector<Real> lambda;                  ///< 1, scheme.viscous_scale = "local"
    std::vector<std::uint8_t> viscousPartner;  ///< 1: takes part in the viscous term
    /// DetectFreeSurface's first pass: 1 surface by n* and the moment, 2 also below beta_min
    /// or with too few neighbours.
    std::vector<std::uint8_t> surfaceCandidate;
    /// sum_j (r_j - r_i) W_ij over all neighbours at r* (DetectFreeSurface; kept only for
    /// pressure.surface_pressure = half_spacing)
    std::vector<Vec2> surfaceMoment;
    std::vector<int> unknownIndex;          ///< PPE row of each particle or -1
    std::vector<int> solvedIndex;           ///< unknownIndex of the last Solve()
    std::vector<int> oldRow;                ///< row of the last Solve() each row continues
    std::vector<std::int32_t> rowParticle;  ///< particle of each PPE row
    /// Rows of the solver: rowParticle's size, less the held particle of a closed flow, whose
    /// row is assembled last (for the source's mean) but not solved.
    int solvedRows = 0;
    /// One thread's assembled rows, merged, in row order: columns and values apart (12 bytes
    /// an entry, not a pair's 16) and grown by a quarter, not doubled, when full (at 1 M
    /// particles the buffers, which live beside the solver's copy, were a quarter of the
    /// peak memory).
    struct RowBlock {
        std::vector<int> cols;
        std::vector<Real> vals;
        /// Appends a row's entries.
        void Append(const std::vector<std::pair<int, Real>>& e);
    };
    /// Thread t's contiguous block of rows blockFirstRow[t] .. blockFirstRow[t + 1] - 1 in
    /// blocks[t] (one buffer a thread, not one a row: a row's vector kept the capacity of its
    /// unmerged entries, 0.5 kB a particle).
    std::vector<RowBlock> blocks;
    std::vector<int> blockFirstRow;
    std::vector<int> rowCount;  ///< merged entries of each row
    std::vector<Real> rowRhs;
    /// RelaxationTarget::Position: the relaxation's source of each row, and its pressure p_r
    /// (Pa) of each particle, which moves the positions alone (Correct).
    std::vector<Real> rowRhsRelax, pRelax;
    /// RelaxationTarget::Position in effect for the last Assemble() (the relaxation into
    /// rowRhsRelax, solved by SolveRelaxation, applied by Correct).
    bool relaxApart = false;
    std::vector<std::int64_t> bndOffset;  ///< boundary extrapolation (CSR)
    std::vector<std::int32_t> bndFluid;
    std::vector<Real> bndWeight, bndConst;
};

}  // namespace nigori

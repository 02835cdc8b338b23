#pragma once
/// All settings of a simulation, with defaults and units, kept apart from the state.
/// The TOML case loader (case/) fills these; core never reads files. A field set by a case key
/// names the key and its unit (1: dimensionless); the key registry (case/keys/, cases/README.md)
/// holds its description.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "base.h"

namespace nigori {

/// A rectangle of fluid filled with particles on the square lattice of spacing d0.
struct FluidBlock {
    std::string name;        ///< case key fluid[].name
    Vec2 lower{0, 0};        ///< m; case key fluid[].box (x0, y0)
    Vec2 upper{0, 0};        ///< m; case key fluid[].box (x1, y1)
    Real density = 0;        ///< kg/m^3; case key fluid[].density; 0 means fluid.rho0
    Real concentration = 0;  ///< 1; case key fluid[].concentration (turbidity.md §6.1)
    int limit = 0;           ///< case key fluid[].limit
    /// m; case key fluid[].polygon: a simple polygon filled instead of the box (lower, upper
    /// are then its bounding box).
    std::vector<Vec2> polygon{};
    std::string below{};  ///< case key fluid[].below: only points with y < this formula of x
    /// Case key fluid[].velocity: the initial u and v (m/s) as formulas of x and y ("": 0).
    std::array<std::string, 2> velocity{};
    /// Case key fluid[].concentration given as a formula of x and y ("": the number).
    std::string concentrationExpr{};
};

/// Tangential condition of a wall in the viscous operator (density_currents.md §2).
enum class WallSlip {
    NoSlip,   ///< the wall's particles take part in the viscous term (ghost velocities)
    FreeSlip  ///< they do not: no shear stress at the wall
};

/// A wall given as a polyline along its fluid-facing surface; wall and dummy particle layers
/// are generated behind it at (k + 1/2) d0, k = 0 (wall layer), 1..nd (dummy layers).
/// A prescribed rigid translation of a wall (issue 17): at `velocity` from `start` to `stop`,
/// at rest before and after.
struct WallMotion {
    Vec2 velocity{0, 0};  ///< m/s; case key wall[].motion.velocity
    Real start = 0;       ///< s; case key wall[].motion.start
    Real stop = -1;       ///< s; case key wall[].motion.stop (< 0: never stops)
    /// Case key wall[].motion.velocity given as formulas of t (s): [u(t), v(t)] in m/s, from
    /// start to stop; "" takes that component from velocity. Integrated by WallPath
    /// (wall_motion.h).
    std::array<std::string, 2> velocityFormula{};
    bool HasFormula() const { return !velocityFormula[0].empty() || !velocityFormula[1].empty(); }
    bool Moves() const { return HasFormula() || velocity.x() != 0 || velocity.y() != 0; }
    /// m, the displacement from the case's points at time t (s) of the constant velocity
    /// (a formula's: WallPath).
    Vec2 Displacement(Real t) const {
        const Real end = stop >= 0 ? stop : t;
        const Real moving = std::max(Real(0), std::min(t, end) - start);
        return moving * velocity;
    }
};

struct WallPolyline {
    std::string name;                  ///< case key wall[].name
    std::vector<Vec2> points;          ///< m; case key wall[].points (at t = 0)
    bool solidOnRight = true;          ///< case key wall[].solid_side (true: "right")
    WallSlip slip = WallSlip::NoSlip;  ///< case key wall[].slip
    WallMotion motion{};               ///< case keys wall[].motion.*
};

enum class ProbeKind {
    Front,         ///< leading edge of the fluid on the floor
    Pressure,      ///< point pressure (Shepard average)
    CurrentFront,  ///< furthest bed position where the near-bed concentration > threshold
    Deposit        ///< sediment mass deposited on the walls with x in a range (kg/m)
};

/// An outlet ([[outlet]]): a segment from a to b with the fluid on its left (walking from a to
/// b, as walls are walked); fluid that passes it to the right, within its span, is removed, and
/// the sediment it carries is booked as carried out (issue 17 item 4).
struct OutletSettings {
    std::string name;  ///< case key outlet[].name
    Vec2 a{0, 0};      ///< m; case key outlet[].points (first)
    Vec2 b{0, 0};      ///< m; case key outlet[].points (second)
    /// Whether x lies behind the segment (the right side of a -> b), within its span and less
    /// than `band` (m) from its line.
    bool Passed(const Vec2& x, Real band) const {
        const Vec2 e = b - a;
        const Real len2 = e.squaredNorm();
        const Real along = (x - a).dot(e);
        if (!(len2 > 0) || along < 0 || along > len2) return false;
        const Real left = (e.x() * (x.y() - a.y()) - e.y() * (x.x() - a.x())) / std::sqrt(len2);
        return left < 0 && left > -band;
    }
};

/// An inlet ([[inlet]], issue 17 item 4): a segment from a to b with the fluid on its left.
/// Behind it (on its right) a buffer of `layers` rows of particles on the lattice moves into
/// the domain at the normal speed Speed(t); a buffer particle that crosses the segment becomes
/// fluid and a new one takes its place at the back of the buffer (Simulation::AdvanceInlets).
/// The buffer is a boundary for the pressure (extrapolated, as a wall moving at the inflow
/// speed), the number density and the viscous term; it carries the inflow's concentration.
struct InletSettings {
    std::string name;        ///< case key inlet[].name
    Vec2 a{0, 0};            ///< m; case key inlet[].points (first)
    Vec2 b{0, 0};            ///< m; case key inlet[].points (second)
    Real velocity = 0;       ///< m/s; case key inlet[].velocity (0: from flux)
    Real flux = 0;           ///< m^2/s, volume per metre; case key inlet[].flux (0: velocity)
    Real concentration = 0;  ///< 1; case key inlet[].concentration
    Real density = 0;        ///< kg/m^3 of the carrier fluid; case key inlet[].density (0: rho0)
    Real start = 0;          ///< s; case key inlet[].start
    Real stop = -1;          ///< s; case key inlet[].stop (< 0: never stops)
    Real ramp = 0;           ///< s; case key inlet[].ramp: the speed rises linearly over it

    /// Unit tangent a -> b and the unit normal into the fluid (its left).
    Vec2 Tangent() const { return (b - a).normalized(); }
    Vec2 Normal() const {
        const Vec2 e = Tangent();
        return Vec2(-e.y(), e.x());
    }
    /// Number of buffer columns, spaced d0 (m) along the segment and centred on it.
    int Columns(Real d0) const {
        return std::max(1, static_cast<int>(std::lround((b - a).norm() / d0)));
    }
    /// m/s, the full normal speed: velocity, or flux over the columns' width.
    Real FullSpeed(Real d0) const { return velocity > 0 ? velocity : flux / (Columns(d0) * d0); }
    /// m, how far the buffer has moved at time t (s): the integral of the speed, which is 0
    /// before start, rises linearly over ramp and is 0 again after stop.
    Real Displacement(Real t, Real d0) const {
        const Real u = FullSpeed(d0);
        const auto ramped = [&](Real s) {  // integral from start to start + s, s >= 0
            if (ramp <= 0) return u * s;
            if (s <= ramp) return u * s * s / (2 * ramp);
            return u * (ramp / 2 + (s - ramp));
        };
        const Real end = stop >= 0 ? std::min(t, stop) : t;
        return end > start ? ramped(end - start) : Real(0);
    }
    /// Whether the inlet still moves at or after time t (s).
    bool ActiveAfter(Real t) const { return stop < 0 || t < stop; }
};

/// A point or line measurement written as one column of diagnostics.csv ([[probe]]).
struct ProbeSettings {
    ProbeKind kind = ProbeKind::Pressure;  ///< case key probe[].kind
    std::string name;                      ///< case key probe[].name
    Vec2 position{0, 0};                   ///< m; case key probe[].position
    Real band = 0;                         ///< m; case key probe[].band
    Real threshold = 0.01;                 ///< 1; case key probe[].threshold
    Vec2 direction{1, 0};                  ///< case key probe[].direction
    Vec2 xRange{-1e30, 1e30};              ///< m; case key probe[].x_range
};

/// What the step itself tracks for the diagnostics.
struct DiagnosticsSettings {
    /// m; case key diagnostics.front_reference_x. The end time of the first step at which the
    /// first current_front probe reaches it is kept in the counters
    /// (SimulationCounters::frontPassTime), so t_f = t - that time is known to restarts and
    /// branches.
    Real frontReferenceX = 0;
};

struct ParticleSettings {
    Real spacing = 0.01;        ///< m; case key particles.spacing
    Real smoothingRatio = 1.2;  ///< 1; case key particles.smoothing_ratio (Wendland C2)
};

struct FluidSettings {
    Real rho0 = 1000.0;      ///< kg/m^3; case key water.density
    Real nu = 1.0e-6;        ///< m^2/s; case key water.viscosity
    Vec2 gravity{0, -9.81};  ///< m/s^2; case key physics.gravity
};

struct TimeSettings {
    Real end = 1.0;              ///< s; case key time.end
    Real cfl = 0.1;              ///< 1; case key time.cfl (isph.md §13)
    Real maxDt = 4.0e-3;         ///< s; case key time.max_dt
    Real minDt = 1.0e-8;         ///< s; case key time.min_dt
    Real viscousNumber = 0.125;  ///< 1; case key time.viscous_number
    /// 1; case key time.gravity_number: dt <= gravity_number sqrt(d0 / |g|). Water at rest
    /// under a free surface is unstable above about 0.11 (d0 = 1 cm and 5 mm): the noise
    /// grows until DS or a blow-up stops it (docs/research/b8-lock-exchange, the still tank).
    Real gravityNumber = 0.09;
};

/// HL normalisation kappa_HL (isph.md §7.3, uncertainty register §16.2).
enum class HlKappa {
    Consistent,   ///< kappa = 1/2: continuum-consistent with the SPH divergence
    Unnormalised  ///< kappa = 1: raw W'' - W'/r weight
};

/// Where dynamic stabilisation acts.
enum class DsZone {
    Everywhere,   ///< every fluid particle (isph.md §10.2)
    FreeSurface,  ///< only near the free surface (flagged particles and two kernel supports below)
    /// Near the free surface as FreeSurface, and within one kernel support of a wall particle,
    /// where DS is the contact guard that keeps fluid off the wall; shifting at the flow's speed
    /// holds the interior. The default (issue 14 item 3; docs/research/b8-lock-exchange, "DS
    /// near the free surface and the walls only"): in the lock exchange DS's buoyant work falls
    /// from 55 to 28-40 % of the release at 1 cm and from 31 to 16 % at 5 mm, the fronts as
    /// before. Near the free surface alone the interior is quieter still, but the K&O dam
    /// break's surge then no longer converges in the step: at cfl 0.05 a particle squeezed out
    /// at the tip runs 3.7 % ahead of cfl 0.1's front by T = 1.75 (0.4 % with the walls).
    Boundaries
};

/// What the PPE's density relaxation gamma eps / tau^2 moves (scheme.relaxation_target).
enum class RelaxationTarget {
    /// Its pressure is part of p and corrects the velocity, so the particles keep the momentum
    /// of the correction (Asai et al. 2012).
    Velocity,
    /// Its pressure p_r is solved apart (the same matrix) and moves the positions alone,
    /// dr = -dt^2 <(1/rho) grad p_r>, as shifting does (the two-step projection of Hu & Adams
    /// 2007): the density error is taken back without a velocity kick.
    Position
};

/// The time scale tau of a feedback on the particle spacing or the density error: DS's kick
/// C_DS delta / (2 tau) (isph.md §10), or the PPE's density-error terms (§6.2, §7.4).
enum class FeedbackTime {
    /// tau = dt (Tsuruta et al. 2013 for DS, Asai et al. 2012 and Khayyer & Gotoh 2011 for
    /// the PPE): DS pushes a pair C_DS of the way back to d_DS in every step, whatever its
    /// length. As a force that is a spring of stiffness C_DS / dt^2 (the kick is one
    /// symplectic-Euler step of it), so halving dt makes it four times stiffer; the PPE's
    /// relaxation gamma eps / dt^2 likewise, and ECS's eps term twice.
    Step,
    /// tau = the step of a still fluid, min(time.max_dt, time.gravity_number sqrt(d0 / |g|)):
    /// DS's kick is C_DS delta dt / (2 tau^2), the same spring whatever dt. Equal to Step
    /// where dt = tau (a gravity_number-limited step), weaker per step by (dt / tau)^2 below.
    Fixed,
    /// tau = the step the rules would take at time.cfl = scheme.feedback_cfl:
    /// min(Fixed's tau, feedback_cfl d0 / max|u|), never below dt. The spring of a flow does
    /// not depend on time.cfl up to feedback_cfl, and is Step's at that cfl.
    Flow
};

/// Scale of the laminar viscous Laplacian (isph.md §7.3).
enum class ViscousScale {
    /// Divided by its value for |r|^2/4 on the square lattice (1 if the lattice sums were
    /// exact; 0.960 for HL with kappa = 1/2 at h = 1.2 d0), as MPS divides by its lambda: the
    /// lattice sums at a fixed h/d0 do not converge with d0, so without it a body-force-driven
    /// channel runs 4 % fast at every spacing.
    Lattice,
    /// Each pair scaled by 2 / (lambda_i + lambda_j), lambda_i the particle's own Laplacian of
    /// |r|^2/4 (at least the lattice's): the lattice's value on a lattice, about 1.006 once
    /// shifting has disordered it (Taylor-Green vortices), so both keep the viscosity.
    Local,
    None  ///< the kernel's continuous normalisation only
};

/// Velocity the wall and dummy particles of a no-slip wall carry in the viscous term.
enum class WallVelocity {
    /// Adami et al. (2012): u_g = 2 u_w - <u_f>, the Shepard average of the fluid around the
    /// boundary particle mirrored about the wall's velocity; wall and dummy layers take part.
    Ghost,
    /// The wall layer at the wall's own velocity, dummies left out (the form before the ghost
    /// velocities; weaker no-slip, the zero of u at the wall layer, d0/2 behind the surface).
    AtRest
};

/// What shifting does across a sharp density interface.
enum class ShiftingInterface {
    Tangential,  ///< the interface-normal part is removed, as at a free surface
    Full         ///< shifts cross it like anywhere else (mixes density)
};

/// What shifting does to particles flagged free-surface.
enum class ShiftingSurface {
    /// Not shifted (their fluid neighbours still shift along the surface). A tangential shift
    /// of the surface row moves it down the kernel sum's gradient along the surface, which at a
    /// thin tip points ahead: the dam-break surge then runs 8 % further ahead of the
    /// experiments (density_currents.md §4).
    Fixed,
    Tangential  ///< shifted along the surface (Lind et al. 2012), the normal part removed
};

/// The speed U in the shifting diffusivity D = A h U dt.
enum class ShiftingSpeed {
    Local,  ///< |u_i| (Skillen et al. 2013): no shift where the fluid is at rest
    /// max |u| of the fluid (Xu, Stansby & Laurence 2009): a stagnation point inside a flow
    /// (Taylor-Green vortices) is shifted too, where |u_i| -> 0 leaves its lattice to tear
    Max,
    /// h |S_i|, |S| = sqrt(2 S : S) the strain rate of the GC velocity gradient (|du/dy| in
    /// a simple shear): the rate at which the flow deforms the particle arrangement. The same
    /// in every Galilean frame, zero for a rigid motion, and largest in a shear layer, where
    /// the two streams of a density current meet at |u| ~ 0.
    Strain
};

/// What shifting does to the velocity u.
enum class ShiftingVelocity {
    /// u_i += (dr_i . grad) u_i with the GC gradient (the velocity at the new position to first
    /// order) wherever the fluid is of one density, near the free surface (the zone of
    /// shifting's tangential rule) and within a kernel support of a wall; where the density
    /// varies in the interior (|grad rho| h > shifting_interface_threshold rho0) the particle
    /// carries its u as it carries its C. The default: the stratified shear layer at 5 mm then
    /// carries none of its 3600 particles across the interface (85-103 with Taylor), while the
    /// lock's fronts, the dam break and the Taylor-Green vortices are as with Taylor (uniform
    /// density gives the same bits). docs/research/b8-lock-exchange.
    InterfacesCarried,
    /// The Taylor correction everywhere (the default before 2026-12-25).
    Taylor,
    /// u moves with the particle everywhere: the dam-break surge then runs 20 % ahead of the
    /// experiments and 8 % ahead of itself at half the step, the 1 cm lock slows (Fr 0.434)
    /// and the 100 x 100 Taylor-Green decay misses its 2 %. A study option.
    Carried
};

/// What shifting does to the concentration C.
enum class ShiftingConcentration {
    Taylor,  ///< C_i += dr_i . grad C_i, rescaled so that sum C is unchanged
    Carried  ///< C moves with the particle
};

/// Density of a pair in the PPE Laplacian, the pressure gradient and the extrapolated wall
/// pressure (density_currents.md §5).
enum class PairDensity {
    /// The average along the segment r_i -> r_j of the nearest-particle density field (each
    /// particle's density over its Voronoi cell; a wall or dummy particle takes the density of
    /// its nearest fluid particle, the fluid mirrored across the wall). For a layered fluid at
    /// rest on a lattice the hydrostatic pressure then balances gravity pair by pair, however
    /// sharp the interface: a 1 % jump one spacing thick stays at rest (max|u| 3e-5 ... 8e-5
    /// m/s for 12 s at 1 cm, as a tank of one density; docs/research/b8-lock-exchange). The
    /// default. Only pairs of different densities are walked, each once a step.
    Path,
    /// (rho_i + rho_j) / 2, walls and dummies the Shepard average of their fluid neighbours:
    /// exact where the density varies linearly, but at a jump one spacing thick the pairs that
    /// span two rows see the wrong weight of each layer, and the side walls start a motion
    /// that grows (1 %: 3e-3 m/s at 6 s, 1e-2 at 12 s).
    Mean
};

/// The five enhancements of ISPH-HS-HL-ECS-GC-DS; each can be switched off to compare
/// with the plain scheme.
struct SchemeSettings {
    bool hs = true;                            ///< case key scheme.hs
    bool ecs = true;                           ///< case key scheme.ecs
    bool hl = true;                            ///< case key scheme.hl
    bool gc = true;                            ///< case key scheme.gc
    bool ds = true;                            ///< case key scheme.ds
    HlKappa hlKappa = HlKappa::Consistent;     ///< case key scheme.hl_kappa
    Real dsCoefficient = 0;                    ///< 1; case key scheme.ds_coefficient (§10.3)
    Real dsThreshold = 0;                      ///< 1; case key scheme.ds_threshold (§10.2)
    DsZone dsZone = DsZone::Boundaries;        ///< case key scheme.ds_zone
    FeedbackTime dsTime = FeedbackTime::Step;  ///< case key scheme.ds_time
    /// Case key scheme.density_time: tau of the PPE's density-error terms, the relaxation
    /// gamma eps / tau^2 and ECS's |Dn/Dt| eps / (n0 tau) (Step: tau = dt).
    FeedbackTime densityTime = FeedbackTime::Step;
    /// 1; case key scheme.feedback_cfl: the cfl whose step is tau of FeedbackTime::Flow
    Real feedbackCfl = 0.2;
    WallVelocity wallVelocity = WallVelocity::Ghost;  ///< case key scheme.wall_velocity
    ViscousScale viscousScale = ViscousScale::None;   ///< case key scheme.viscous_scale
    /// Case key scheme.shifting: particles move down the gradient of the kernel sum
    /// C = sum V W, with velocities Taylor-corrected to the new position.
    bool shifting = true;
    Real shiftingCoefficient = 2;                      ///< 1; case key scheme.shifting_coefficient
    ShiftingSpeed shiftingSpeed = ShiftingSpeed::Max;  ///< case key scheme.shifting_speed
    /// Case key scheme.shifting_interface: keep (Full) or remove (Tangential) the part of a
    /// shift along grad rho where the density interface is sharp (density_currents.md §4).
    ShiftingInterface shiftingInterface = ShiftingInterface::Full;
    ShiftingSurface shiftingSurface = ShiftingSurface::Fixed;  ///< case key scheme.shifting_surface
    /// 1; case key scheme.shifting_interface_threshold: |grad rho| h / rho0 from which an
    /// interface counts as sharp.
    Real shiftingInterfaceThreshold = 1e-4;
    /// Case key scheme.shifting_velocity.
    ShiftingVelocity shiftingVelocity = ShiftingVelocity::InterfacesCarried;
    /// Case key scheme.shifting_concentration: Taylor-correct C along the shift (total kept
    /// exact) or let the particle carry its C.
    ShiftingConcentration shiftingConcentration = ShiftingConcentration::Carried;
    PairDensity pairDensity = PairDensity::Path;  ///< case key scheme.pair_density
    /// 1; case key scheme.pair_density_threshold: |rho_i - rho_j| / rho0 from which a pair
    /// takes the path density; closer pairs take the mean, which differs from it by less than
    /// half that (a relative weight). Pairs of one density cost nothing; the settling column
    /// (nearly every pair differs) costs about 10 % more a step than with the mean.
    Real pairDensityThreshold = 1e-3;
    Real shiftingMax = 0.1;  ///< 1; case key scheme.shifting_max
    /// 1; case key scheme.interface_viscosity: alpha of the viscosity nu_I = alpha sqrt(g
    /// (drho / rho0) d0^3) beside a density difference drho (Projection::AddInterfaceViscosity).
    Real interfaceViscosity = 0.1;
    /// 1 (of d0); case key scheme.list_skin: neighbour-list radius beyond what the step needs
    /// (NeighbourSkin). It changes only the grid's cell size, so the order in which each
    /// particle's sums are taken: runs that differ in it differ in round-off alone, the
    /// members of an ensemble (tools/study-lock --members).
    Real listSkin = 0;
    Real densityRelaxation = 0.05;  ///< 1; case key scheme.density_relaxation (Asai et al. 2012)
    /// Case key scheme.relaxation_target.
    RelaxationTarget relaxationTarget = RelaxationTarget::Velocity;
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

/// Which particles of n* < beta n0 are free surface (case key free_surface.detection).
enum class SurfaceDetection {
    /// Only those whose neighbours lie to one side (the kernel-weighted centroid of their
    /// neighbourhood at least free_surface.asymmetry d0 away) beside another such particle,
    /// or with n* below beta_min n0. A rarefied particle inside the fluid, with neighbours
    /// all round, is not a surface; nor is a lone one (a surface is a chain).
    Asymmetric,
    NumberDensity  ///< every one (MPS, Koshizuka & Oka 1996)
};

struct FreeSurfaceSettings {
    Real beta = 0;          ///< 1; case key free_surface.beta (isph.md §4.1)
    int minNeighbours = 4;  ///< case key free_surface.min_neighbours
    SurfaceDetection detection = SurfaceDetection::Asymmetric;  ///< free_surface.detection
    /// d0; case key free_surface.asymmetry: |sum_j (r_j - r_i) W_ij| / n*_i from which a
    /// particle of n* < beta n0 is free surface; 0: automatic, 0.2 of a flat surface's top
    /// row's (0.238 d0 at h = 1.2 d0, so 0.048 d0).
    Real asymmetry = 0;
    /// 1; case key free_surface.beta_min: n* / n0 below which a particle is free surface
    /// however its neighbours lie (a film one particle thick); 0: automatic, 0.9 of a flat
    /// surface's top row's (0.809 at h = 1.2 d0, so 0.728).
    Real betaMin = 0;
};

enum class Preconditioner {
    Jacobi,              ///< diagonal
    IncompleteCholesky,  ///< IC (CG) or ILUT (BiCGSTAB), factorised every step
    Amg,                 ///< smoothed-aggregation multigrid V-cycle (amg_preconditioner.h)
    Auto                 ///< Amg from AutoAmgRows unknowns up, Jacobi below
};

/// Unknowns from which Preconditioner::Auto picks the multigrid V-cycle: every size. Measured
/// on the K&O dam break (nigori_bench, 60 steps, 2 threads): 800 fluid particles 4.1-4.3 ms/step
/// against 5.4-5.9 with Jacobi (57 iterations), 3 200 13.6-15.5 against 20.9-24.3 (114); the
/// threshold was 6000 before. Below 200 unknowns the V-cycle is a dense LU, an exact solve.
constexpr int AutoAmgRows = 1;

/// d_DS / d0 of scheme.ds_threshold = 0 (automatic): 0.9, isph.md §10.2's 1 - C_r at the
/// default cfl 0.1, but fixed rather than 1 - cfl. Tied to the cfl, DS reached more pairs the
/// smaller the step, and its work per second grows as 1/dt: the K&O dam break at L/40 to
/// t = 0.3 s with cfl 0.05 ran 13.8 % off the experiments after the fitted shift, against 6.0 %
/// at cfl 0.1 (DS work 3.9 against 1.3 J/m); with d_DS = 0.9 d0 at both, 5.7 and 6.0 %, the
/// fronts within 0.5 % of each other. (1 - cfl) itself: set scheme.ds_threshold to it.
constexpr Real AutoDsThreshold = 0.9;

/// Iterations beyond those of the solve that built the kept multigrid hierarchy from which
/// the next solve builds it anew (PressureSettings::amgReuse).
constexpr int AmgReuseMargin = 2;

struct PressureSettings {
    Preconditioner preconditioner = Preconditioner::Auto;  ///< case key pressure.preconditioner
    Real tolerance = 1.0e-8;                               ///< 1; case key pressure.tolerance
    int maxIterations = 2000;                              ///< case key pressure.max_iterations
    bool warmStart = true;                                 ///< case key pressure.warm_start
    bool clampNegative = false;                            ///< case key pressure.clamp_negative
    /// Solves (time steps) one multigrid hierarchy serves; case key pressure.amg_reuse. The
    /// finest level always takes the step's matrix (AmgPreconditioner::Refresh); the coarse
    /// levels are built anew after this many solves, after an output time, at a restart
    /// point (Simulation::AtRestartPoint) and when the iterations grow by more than
    /// AmgReuseMargin. 1: built every step. Measured on the K&O dam break at 12.8 k fluid
    /// particles (nigori_bench, 2 threads): the solve 0.39 s against 0.24 s over 50 steps at
    /// 10, with 5.3 iterations against 5.0.
    int amgReuse = 10;
    WallPressure wall = WallPressure::Extrapolated;  ///< case key pressure.wall
    /// Extrapolated walls: acceleration a_f in p_b = <p_f + rho_f a_f . (r_b - r_f)>; case key
    /// pressure.wall_acceleration.
    enum class WallAcceleration {
        Full,    ///< (u*_f - u_b)/dt, the projection's predicted acceleration
        Normal,  ///< its wall-normal part plus the tangential part of g
        Gravity  ///< g - a_w (Adami et al. 2012; a_w = 0 for a fixed wall)
    } wallAcceleration = WallAcceleration::Normal;
    /// Fluid without a free surface (closed or periodic): the PPE is singular, solvable only
    /// for a source of zero sum; case key pressure.closed_source.
    enum class ClosedSource {
        MeanFree,  ///< the mean of the source is removed (the solvable system nearest to it)
        Pinned     ///< as assembled: its excess passes through the one pinned particle
    } closedSource = ClosedSource::MeanFree;
    /// The Dirichlet value of a particle flagged free surface; case key
    /// pressure.surface_pressure.
    enum class SurfacePressure {
        Zero,  ///< p = 0 at the particle (isph.md §4.3); the default
        /// p = rho_i max(0, -g . n_i) d0 / 2, n_i the outward normal of its neighbourhood's
        /// moment (where the surface meets a wall, along the nearest wall particle's surface):
        /// the hydrostatic pressure half a spacing below the surface, where the particle's
        /// centre sits (its volume reaches up to the surface). The still column's bottom
        /// pressure is then rho g H within 0.03 % (1.0 % low with Zero), and in the 1 cm lock
        /// exchange DS's work falls from 38-44 to 31-34 % of the buoyant release at 16 s, the
        /// front as before; at 5 mm it changes little (docs/research/b8-lock-exchange,
        /// thirteenth stop).
        /// Not yet the default: the slow suite and the McLeod study are to be run with it.
        HalfSpacing
    } surfacePressure = SurfacePressure::Zero;
};

/// Bounds of the computational domain; fluid particles that leave it are retired.
struct DomainSettings {
    bool automatic = true;  ///< derive from the geometry (bounding box + margin)
    Vec2 lower{0, 0};       ///< m; case key domain.lower
    Vec2 upper{0, 0};       ///< m; case key domain.upper
    /// Periodic along x (y): the period is upper - lower, particles leaving through one side
    /// come back through the other and pairs are taken at their nearest image (issue 17).
    bool periodicX = false;  ///< case key domain.periodic_x
    bool periodicY = false;  ///< case key domain.periodic_y
};

/// Settling model (turbidity.md §1, §3): how the grains' velocity relative to the fluid is
/// found and how the settling flux -div(u_s C) is discretised.
enum class SettlingModelKind {
    None,    ///< no settling: C is a passive scalar (diffusion only)
    Model1,  ///< constant (Stokes) settling velocity, Kristof's donor branch (paper eq. 3)
    Model2   ///< velocity from the fluid acceleration (eq. 4), hindered (eq. 5), eq. 6 branch
};

/// Drag law of the single-grain settling speed: w f(Re_p) = w_Stokes.
enum class DragLaw {
    Auto,            ///< stokes for model_1, linear for model_2 (the paper's choices)
    Stokes,          ///< f = 1
    Linear,          ///< f = 1 + 0.15 Re_p (the paper's eq. 4 as written)
    SchillerNaumann  ///< f = 1 + 0.15 Re_p^0.687 (Schiller & Naumann 1933)
};

/// Pair flux of Model-2 across a pair, per component (turbidity.md §1.3 caveat).
enum class SettlingFlux {
    Godunov,  ///< exact Riemann flux of f(C) = w0 C (1 - C)^n (donor below the flux maximum)
    Donor     ///< plain donor (upwind) value, also above the flux maximum C = 1/(n+1)
};

/// How the bed shear (Shields number) is found from the near-wall flow (turbidity.md §2.4).
enum class ShieldsMethod {
    LogSmooth,  ///< smooth-wall log law u_t/u* = ln(E y u*/nu)/kappa, viscous below y+ = 11
    LogRough,   ///< rough log law u_t/u* = ln(30 y / k_s)/kappa, k_s = 2.5 d50
    Viscous,    ///< viscous sublayer u*^2 = nu u_t / y
    Fixed       ///< a prescribed Shields number (sediment.pickup.shields_fixed)
};

struct PickupSettings {
    bool enabled = false;                              ///< case key sediment.pickup.enabled
    Real tauC = 0.05;                                  ///< 1; case key sediment.pickup.tau_c
    Real cp = 0.00033;                                 ///< 1; case key sediment.pickup.cp
    ShieldsMethod shields = ShieldsMethod::LogSmooth;  ///< case key sediment.pickup.shields
    Real shieldsFixed = 0;  ///< 1; case key sediment.pickup.shields_fixed
    Real kappa = 0.4;       ///< 1; case key sediment.pickup.kappa
    Real logE = 9.0;        ///< 1; case key sediment.pickup.log_e
    Real roughness = 2.5;   ///< 1; case key sediment.pickup.roughness
};

/// Hindered settling of a suspension of several grain sizes (issue 16).
enum class HinderedLaw {
    /// Masliyah (1979) / Lockett & Bassoon (1979): the slip velocity of class k is its
    /// single-grain speed times (1 - C)^(n-2) (rho_s,k - rho_mix) / (rho_s,k - rho_l), and its
    /// velocity relative to the mixture is that slip less sum_j C_j slip_j (C the total).
    Mlb,
    /// The single-size Richardson-Zaki factor (1 - C)^n of the total C applied to each class.
    RichardsonZaki
};

/// One grain-size class of the sediment ([[sediment.class]], or made by
/// sediment.distribution).
struct SedimentClass {
    std::string name;   ///< case key sediment.class[].name: labels the class's outputs
    Real d = 0;         ///< m; case key sediment.class[].d
    Real fraction = 0;  ///< 1; case key sediment.class[].fraction, of every block's sediment
    Real rhoS = 0;      ///< kg/m^3; case key sediment.class[].rho_s (0: sediment.rho_s)
};

/// A log-normal grain-size distribution discretised into classes of equal mass
/// (sediment.distribution).
struct GrainDistribution {
    bool enabled = false;  ///< given in the case
    Real d50 = 110e-6;     ///< m, median diameter
    Real sigmaG = 1.3;     ///< 1, geometric standard deviation (> 1)
    int classes = 5;       ///< number of equal-mass classes
};

struct SedimentSettings {
    SettlingModelKind model = SettlingModelKind::None;  ///< case key sediment.model
    Real d50 = 110e-6;                                  ///< m; case key sediment.d50
    Real rhoS = 3220;                                   ///< kg/m^3; case key sediment.rho_s
    /// 1; case key sediment.hindered_exponent (Richardson & Zaki 1954).
    Real hinderedExponent = 4.65;
    DragLaw drag = DragLaw::Auto;               ///< case key sediment.drag
    SettlingFlux flux = SettlingFlux::Godunov;  ///< case key sediment.flux
    Real cMax = 0.6;                            ///< 1; case key sediment.c_max
    Real diffusivity = 0;                       ///< m^2/s; case key sediment.diffusivity
    /// Case key sediment.lattice_normalisation: the value on the initial lattice is the SPH
    /// factor 0.964 at h = 1.2 d0, one scalar per operator, so conservation is kept.
    bool latticeNormalisation = true;
    Real accelFilterTime = 0.02;  ///< s; case key sediment.accel_filter_time
    bool accelShepard = true;     ///< case key sediment.accel_shepard
    Real accelClip = 1.0;         ///< 1; case key sediment.accel_clip
    PickupSettings pickup;        ///< [sediment.pickup]
    /// Grain-size classes; empty: one grain of size d50 and density rho_s (the runs before
    /// classes existed, bit for bit). Made from `distribution` when that is given.
    std::vector<SedimentClass> classes;
    GrainDistribution distribution;              ///< case key sediment.distribution
    HinderedLaw hinderedLaw = HinderedLaw::Mlb;  ///< case key sediment.hindered_law
};

enum class TurbulenceModelKind { None, KEpsilon };

/// Standard k-epsilon (isph.md §12) with log-law wall functions.
struct TurbulenceSettings {
    TurbulenceModelKind model = TurbulenceModelKind::None;  ///< case key turbulence.model
    Real sigmaK = 1.0;                                      ///< 1; case key turbulence.sigma_k
    Real sigmaEps = 1.3;                    ///< 1; case key turbulence.sigma_epsilon
    Real cMu = 0.09, c1 = 1.44, c2 = 1.92;  ///< 1; case keys turbulence.c_mu, c1, c2
    Real kInitial = 1e-6;                   ///< m^2/s^2; case key turbulence.k_initial
    Real epsInitial = 1e-6;                 ///< m^2/s^3; case key turbulence.epsilon_initial
    Real kMin = 1e-10;                      ///< m^2/s^2; case key turbulence.k_min
    Real epsMin = 1e-10;                    ///< m^2/s^3; case key turbulence.epsilon_min
    bool realizability = false;             ///< case key turbulence.realizability
    bool wallFunctions = true;              ///< case key turbulence.wall_functions
    Real kappa = 0.41;                      ///< 1; case key turbulence.kappa
    Real logE = 9.8;                        ///< 1; case key turbulence.log_e
};

struct SimulationSettings {
    ParticleSettings particles;
    FluidSettings fluid;
    TimeSettings time;
    SchemeSettings scheme;
    FreeSurfaceSettings freeSurface;
    PressureSettings pressure;
    DomainSettings domain;
    SedimentSettings sediment;
    TurbulenceSettings turbulence;
    std::vector<FluidBlock> fluidBlocks;
    std::vector<WallPolyline> walls;
    std::vector<ProbeSettings> probes;
    std::vector<OutletSettings> outlets;  ///< [[outlet]]
    std::vector<InletSettings> inlets;    ///< [[inlet]]
    DiagnosticsSettings diagnostics;
};

}  // namespace nigori

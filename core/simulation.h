#pragma once
/// A Simulation value owns settings, particle state, the step's neighbour lists and the
/// stages (each with its own scratch); no globals, so several can run side by side. Step()
/// is the recipe of isph.md §14: the stages live in lattice.h, neighbours.h, projection.h,
/// stabilisation.h, sediment_stage.h, turbulence.h and probes.h.
#include <memory>
#include <string>
#include <vector>

#include "energy_budget.h"
#include "kernel.h"
#include "lattice.h"
#include "neighbour_grid.h"
#include "neighbours.h"
#include "particles.h"
#include "probes.h"
#include "projection.h"
#include "sediment_stage.h"
#include "settings.h"
#include "stabilisation.h"
#include "stage_timer.h"
#include "step_status.h"
#include "time_step.h"
#include "wall_motion.h"

namespace nigori {

/// The scalar state of a simulation besides the particle arrays' State fields: with those,
/// everything the next step reads (what a checkpoint stores; derived data is rebuilt).
struct SimulationCounters {
    Real time = 0;  ///< s
    std::int64_t step = 0;
    Real lastDt = 0;  ///< s, size of the last step (the time-step controller's memory)
    int lastIterations = 0;
    Real lastResidual = 0;
    bool lastConverged = true;
    /// m^3/m, sediment volume (suspended + deposited) when the run's lineage started; the
    /// reference of sediment_mass_error.
    Real sedimentInitial = 0;
    Real sedimentRetired = 0;  ///< m^3/m, carried out of the domain by retired particles
    /// s, end time of the first step at which the first current_front probe reached
    /// diagnostics.front_reference_x; < 0 until then (or without such a probe).
    Real frontPassTime = -1;
    /// J/m, the energy budget since the lineage started (energy_budget.h); not in StateHash.
    EnergyCounters energy;
    /// m^3/m, each grain-size class's sedimentInitial (empty for one grain size).
    std::vector<Real> classInitial;
    /// Inlets ([[inlet]]): buffer particles that became fluid since the lineage started, the
    /// sediment volume they brought in (m^3/m; the budget's reference is sedimentInitial plus
    /// this) and each class's share (empty for one grain size or no inflow yet).
    std::int64_t inflowParticles = 0;
    Real sedimentInflow = 0;
    std::vector<Real> classInflow;
};

class TurbulenceModel;  // turbulence.h

class Simulation {
  public:
    explicit Simulation(const SimulationSettings& settings);
    ~Simulation();
    Simulation(const Simulation&) = delete;
    Simulation& operator=(const Simulation&) = delete;

    /// Advance one time step (isph.md §14). dtCap (s) is the time left to the next stop (an
    /// output time); steps are evened out so the stop is reached exactly without a step
    /// shorter than half the stable one. 0 means no stop.
    StepStatus Step(Real dtCap = 0);

    /// Measure the current state (number density is recomputed at the current positions).
    Diagnostics Diagnose();

    const SimulationSettings& Settings() const { return settings; }
    /// Replace the physics and output settings between steps (e.g. another settling model
    /// for a branch). The caller keeps what describes the state (geometry, spacing, blocks)
    /// unchanged; the models are picked anew by name.
    void SetSettings(const SimulationSettings& s);
    const char* SettlingModelName() const;
    ParticleArrays& Particles() { return particles; }
    const ParticleArrays& Particles() const { return particles; }
    Real Time() const { return ctr.time; }
    std::int64_t StepCount() const { return ctr.step; }
    Real LastDt() const { return ctr.lastDt; }
    int LastPpeIterations() const { return ctr.lastIterations; }
    Real LastPpeResidual() const { return ctr.lastResidual; }

    /// Scalar state (time, step, controller memory, sediment budget reference).
    const SimulationCounters& Counters() const { return ctr; }
    /// Restore a saved state: set the counters after overwriting the State fields of
    /// Particles() (same particle count and types as this simulation was built with).
    /// Derived data is rebuilt, so the next Step() continues bit for bit. Counters with
    /// energy.since < 0 (a checkpoint older than the energy budget) start the budget at the
    /// restored state.
    void Restore(const SimulationCounters& c);
    /// The stage after which the last step's state was first seen non-finite (its energy,
    /// or the pressure residual), Stage::Count when it stayed finite: for blow-up messages.
    Stage NonFiniteStage() const { return nonFiniteStage; }
    const StageTimers& Timers() const { return timers; }
    /// Steps and simulated seconds per limit that set the step, since this object was made
    /// (not state: a restart starts them at zero).
    const StepLimitCounts& StepLimits() const { return stepLimits; }
    StageTimers& Timers() { return timers; }
    const WendlandKernel& Kernel() const { return kernel; }
    Real N0() const { return ref.n0; }  ///< 1/m^2, lattice reference number density
    /// Lattice references (n0, n0w, det M0, ...) of the initial spacing.
    const LatticeReference& Lattice() const { return ref; }
    /// m, the computational domain (fluid particles that leave it are retired).
    const DomainBox& Domain() const { return domain; }
    int NumFluid() const;

    /// Whether the next Step() builds every cache that carries over between steps anew (the
    /// PPE's multigrid hierarchy, pressure.amg_reuse), so that a state saved now and
    /// restored continues bit for bit as this simulation does. The run layer takes its
    /// checkpoints only there (at most amg_reuse - 1 steps after their time).
    bool AtRestartPoint() const;
    /// Makes the current state a restart point (CaptureCheckpoint calls it): the next Step()
    /// builds its caches anew, as a simulation restored from this state does.
    void MarkRestartPoint() const { freshCaches = true; }

    /// FNV-1a hash over the raw bits of every State field and of the counters.
    std::uint64_t StateHash() const;

    /// The time step the next Step() would take before any cap (s), and (into `limit`, if
    /// given) which limit set it and (into `speed`) the fastest fluid particle's speed (m/s).
    Real StableTimeStep(StepLimit* limit = nullptr, Real* speed = nullptr) const;

    /// m^3/m: sum over fluid particles of V C; deposits on walls; in retired particles.
    Real SuspendedVolume() const;
    Real DepositedVolume() const;
    Real RetiredVolume() const;
    /// m, value of a current_front probe now: the furthest fluid particle within the probe's
    /// band of a wall, along its direction, where the concentration (Shepard-averaged over
    /// the fluid within r_e, neighbours from g) exceeds its threshold and that is not alone
    /// (a fluid neighbour within r_e); NaN if there is none (no current).
    Real CurrentFrontX(const ProbeSettings& probe, const NeighbourGrid& g) const;
    /// J/m, PE and KE of the fluid now (energy_budget.h).
    MechanicalEnergy MechanicalEnergyNow() const;
    /// The row of OUT/energy.csv of the current state.
    EnergyReport Energy() const;

    /// Whether the state holds sediment (a turbid block, or concentration or deposits set).
    bool HasSediment() const { return sediment.Active(); }

  private:
    void SelectModels();
    /// The step's neighbour lists: radius r_e + skin at r^n (m).
    void BuildStepNeighbours(Real dt);
    /// The lists at r^n with radius r_e (no skin) and the number density over them: the state
    /// between steps (construction, restore, after the trial projection).
    void BuildLevelNeighbours();
    /// Moving walls (wall[].motion): their wall and dummy particles translate by the motion's
    /// displacement from t0 to t0 + dt at the velocity of that step, and the polylines the wall
    /// guard reads are placed at t0 + dt.
    void MoveWalls(Real t0, Real dt);
    /// A flow started with a velocity field (fluid[].velocity): the pressure of a trial
    /// projection over one stable step from the initial state, which holds the advective part
    /// (the carried field's divergence at the moved positions) that keeps the field solenoidal,
    /// so the first step starts from the flow's own pressure, not from p = 0. Positions and
    /// velocities are left as they were; the eddy stress of k-epsilon is left out.
    void SolveInitialPressure();
    /// Inlets ([[inlet]]): each buffer moves by its displacement from t0 to t0 + dt at the
    /// velocity of that step; a buffer particle that crossed its segment becomes fluid (booked
    /// in the counters, its KE + PE in the budget's other work as energy brought in) and a new
    /// buffer particle is appended at the back of the buffer, in index order.
    void AdvanceInlets(Real t0, Real dt);
    /// The wall normal (a Derived field) of every inlet buffer particle, from its inlet.
    void SetInletNormals();
    /// Fluid particles that left through a periodic side come back through the other; the
    /// budget's PE0 and buoyant PE0 (and `before`, the stage's reference) move with them, so
    /// that the released PE of a body-force-driven periodic flow stays continuous.
    void WrapPeriodic(MechanicalEnergy& before);
    /// The polylines of settings.walls at their positions at time t (the case's points plus
    /// the motion's displacement); wallPoints0 holds the case's points.
    void PlaceWalls(Real t);
    std::vector<std::vector<Vec2>> wallPoints0;
    std::vector<Vec2> uLevelN;        ///< m/s, scratch: the step's u^n (the projection's work)
    std::vector<WallPath> wallPaths;  ///< per wall of settings.walls: its motion's path
    /// Sets ctr.frontPassTime at the first step end where the front reaches the reference.
    void TrackFrontPassage();
    /// Starts the energy budget at the current state (PE0, KE0, since = now, terms zero).
    void StartEnergyBudget();
    /// Step status from the PPE verdict, the state's finiteness and whether fluid is left
    /// (hadFluid: the step began with fluid particles).
    StepStatus Verdict(bool hadFluid) const;
    StageContext Context() const {
        return StageContext{settings, kernel, grid, ref.d0, ref.detM0, stepSpeed};
    }
    ProbeContext ProbeCtx() const { return ProbeContext{settings, kernel, ref, domain}; }

    SimulationSettings settings;
    WendlandKernel kernel;
    LatticeReference ref;  ///< lattice references of the initial spacing
    ParticleArrays particles;
    DomainBox domain;
    NeighbourGrid grid;  ///< the step's lists (radius r_e + skin at r^n)
    std::unique_ptr<TurbulenceModel> turbulence;
    Projection projection;
    Stabilisation stabilisation;
    SedimentStage sediment;
    StageTimers timers;
    StepLimitCounts stepLimits;  ///< not state: what set each step of this Simulation's life
    /// m/s, not state: the fastest fluid particle at this step's start (StableTimeStep),
    /// recomputed every step from the state, so a restart sees the same.
    Real stepSpeed = 0;
    Stage nonFiniteStage = Stage::Count;  ///< NonFiniteStage(); not state
    /// The next Step() builds the PPE preconditioner anew: set at the start, on Restore(),
    /// SetSettings(), MarkRestartPoint() and after a step that reached a stop (an output
    /// time, where a run may end and be resumed). Not state: a cache's validity.
    mutable bool freshCaches = true;

    SimulationCounters ctr;
};

}  // namespace nigori

// The ISPH-HS-HL-ECS-GC-DS time step (isph.md §14) as a recipe of stages.
//
// Design notes
// - One neighbour list per step, built at r^n with radius r_e + skin; every stage evaluates
//   the kernel at its own positions (r^n, r*, r^{n+1}) and ignores pairs beyond r_e.
// - Every stage writes only particle i's own entries, so results do not depend on the
//   OpenMP schedule; global reductions are serial in index order.
// - Each stage owns its scratch: Projection (projection.h; projection.cpp: prediction, free
//   surface, correction; projection_ppe.cpp: PPE), Stabilisation (stabilisation.h: DS, shifting,
//   guards), SedimentStage (sediment_stage.h), the turbulence model (turbulence.h); probes.h
//   measures without rewriting state. Simulation keeps the state, the step's lists and the
//   counters.
#include "simulation.h"

#include <algorithm>
#include <cmath>

#include "geometry.h"
#include "time_step.h"
#include "turbulence.h"

namespace nigori {

std::string DescribeStepStatus(StepStatus s) {
    std::string out;
    auto add = [&](const char* m) {
        if (!out.empty()) out += "; ";
        out += m;
    };
    if (s & PressureNotConverged)
        add("pressure solve did not converge (raise pressure.max_iterations, use "
            "pressure.preconditioner = \"amg\", or lower time.cfl)");
    if (s & NonFinite)
        add("a position, velocity or pressure became non-finite (lower time.cfl or "
            "time.max_dt)");
    if (s & TimeStepTooSmall)
        add("the time step fell below time.min_dt (the flow is too violent for this "
            "resolution; lower time.min_dt or refine particles.spacing)");
    if (s & FluidLost)
        add("every fluid particle has left the domain (the step before blew up; lower "
            "time.cfl or time.max_dt)");
    return out.empty() ? "ok" : out;
}

Simulation::Simulation(const SimulationSettings& s) : settings(s) {
    for (const WallPolyline& w : settings.walls) {
        wallPoints0.push_back(w.points);
        wallPaths.emplace_back(w.motion);
    }
    const Real d0 = settings.particles.spacing;
    kernel = WendlandKernel(settings.particles.smoothingRatio * d0);
    ref = ComputeLatticeReference(kernel, d0);
    ResolveAutomatic(ref, settings);
    BuildParticles(settings, particles);
    domain = ResolveDomain(settings, particles, kernel.Support());
    SelectModels();
    turbulence->Initialise(settings, particles);
    BuildLevelNeighbours();
    sediment.Initialise(settings, kernel, d0, particles, grid);
    ctr.sedimentInitial = SuspendedVolume() + DepositedVolume();
    for (std::size_t k = 0; k < particles.Classes(); ++k)
        ctr.classInitial.push_back(SuspendedClassVolume(particles, k, d0) +
                                   DepositedClassVolume(particles, k));
    TrackFrontPassage();
    StartEnergyBudget();
    bool started = false;  // a fluid particle that starts moving (fluid[].velocity)
    for (std::size_t i = 0; i < particles.Size() && !started; ++i)
        started = IsFluidType(particles.type[i]) && !particles.u[i].isZero(0);
    if (started) SolveInitialPressure();
}

Simulation::~Simulation() = default;

void Simulation::SolveInitialPressure() {
    const std::vector<Vec2> x0 = particles.x, u0 = particles.u;
    const Real dt = StableTimeStep();
    BuildStepNeighbours(dt);
    const StageContext ctx = Context();
    projection.MeasureLevelN(ctx, particles);
    // Laminar: the eddy stress needs the turbulence stage's wall viscosity of a step.
    projection.Predict(ctx, ref, particles, dt, false);
    projection.Assemble(ctx, ref, particles, dt);
    projection.Solve(settings, particles);
    freshCaches = true;
    particles.x = x0;
    particles.u = u0;
    BuildLevelNeighbours();
}

void Simulation::SelectModels() {
    sediment.SelectModel(settings.sediment.model);
    turbulence = MakeTurbulenceModel(settings.turbulence.model);
}

void Simulation::SetSettings(const SimulationSettings& s) {
    const bool hadTurbulence = settings.turbulence.model != TurbulenceModelKind::None;
    settings = s;
    freshCaches = true;
    wallPoints0.clear();
    wallPaths.clear();
    for (const WallPolyline& w : settings.walls) {
        wallPoints0.push_back(w.points);
        wallPaths.emplace_back(w.motion);
    }
    PlaceWalls(ctr.time);
    ResolveAutomatic(ref, settings);
    SelectModels();
    // Turbulence switched on for a branch: start from the case's initial k and epsilon.
    if (!hadTurbulence) turbulence->Initialise(settings, particles);
}

const char* Simulation::SettlingModelName() const { return sediment.Model().Name(); }

bool Simulation::AtRestartPoint() const {
    return freshCaches || projection.PreconditionerDue(settings);
}

void Simulation::Restore(const SimulationCounters& c) {
    ctr = c;
    freshCaches = true;
    SetInletNormals();
    PlaceWalls(ctr.time);
    BuildLevelNeighbours();
    sediment.Restore(particles);
    if (ctr.energy.since < 0) {
        StartEnergyBudget();
    } else if (std::isnan(ctr.energy.projectionBuoyant)) {
        // A checkpoint from before the projection's work was counted (format version < 7):
        // the buoyant budget error so far is that work, to the time error of the move.
        const EnergyReport r{ctr.time, MechanicalEnergyNow(), ctr.energy};
        ctr.energy.projectionBuoyant = static_cast<Real>(r.BuoyantBudgetError());
    }
}

void Simulation::StartEnergyBudget() {
    const MechanicalEnergy e = MechanicalEnergyNow();
    ctr.energy = EnergyCounters{};
    ctr.energy.potential0 = static_cast<Real>(e.potential);
    ctr.energy.kinetic0 = static_cast<Real>(e.kinetic);
    ctr.energy.buoyant0 = static_cast<Real>(e.buoyant);
    ctr.energy.since = ctr.time;
}

MechanicalEnergy Simulation::MechanicalEnergyNow() const {
    return MeasureMechanicalEnergy(particles, ref.d0, settings.fluid.gravity, settings.fluid.rho0);
}

EnergyReport Simulation::Energy() const {
    EnergyReport r;
    r.time = ctr.time;
    r.now = MechanicalEnergyNow();
    r.budget = ctr.energy;
    return r;
}

Real Simulation::SuspendedVolume() const { return nigori::SuspendedVolume(particles, ref.d0); }
Real Simulation::DepositedVolume() const { return nigori::DepositedVolume(particles); }
Real Simulation::RetiredVolume() const { return nigori::RetiredVolume(particles, ref.d0); }

Real Simulation::CurrentFrontX(const ProbeSettings& probe, const NeighbourGrid& g) const {
    return nigori::CurrentFrontX(ProbeCtx(), probe, particles, g);
}

int Simulation::NumFluid() const {
    return static_cast<int>(std::count(particles.type.begin(), particles.type.end(),
                                       static_cast<std::uint8_t>(ParticleType::Fluid)));
}

/// The smallest of the advective limits (CFL, gravity start-up and the still surface's
/// gravity_number sqrt(d0 / g), isph.md §13) and each
/// model's diffusion limit: the fluid's with nu + nu_t,max (the turbulence model's eddy
/// viscosity from the state, so that a restart takes the same step) and the sediment's.
Real Simulation::StableTimeStep(StepLimit* limit, Real* speed) const {
    const TimeSettings& t = settings.time;
    const Real d0 = ref.d0;
    Real umax = 0;
    for (std::size_t i = 0; i < particles.Size(); ++i)
        if (IsFluidType(particles.type[i])) umax = std::max(umax, particles.u[i].squaredNorm());
    umax = std::sqrt(umax);
    // An inlet's buffer enters at its full speed (ahead of the fluid it becomes).
    for (const InletSettings& in : settings.inlets)
        if (in.ActiveAfter(ctr.time)) umax = std::max(umax, in.FullSpeed(ref.d0));
    if (speed != nullptr) *speed = umax;
    Real dt = t.maxDt;
    StepLimit by = StepLimit::MaxDt;
    const auto bound = [&](Real candidate, StepLimit l) {
        if (candidate < dt) dt = candidate, by = l;
    };
    if (umax > 0) bound(t.cfl * d0 / umax, StepLimit::Cfl);  // CFL (§13)
    const Real g = settings.fluid.gravity.norm();
    if (g > 0) {
        bound(std::sqrt(2 * t.cfl * d0 / g), StepLimit::GravityStart);         // gravity start-up
        bound(t.gravityNumber * std::sqrt(d0 / g), StepLimit::GravityNumber);  // still surface
    }
    const Real nutMax = turbulence->MaxEddyViscosity(settings.turbulence, particles);
    bound(DiffusionTimeStep(t, kernel, settings.fluid.nu + nutMax), StepLimit::Diffusion);
    bound(sediment.TimeStepLimit(settings, kernel, nutMax), StepLimit::Sediment);
    if (limit != nullptr) *limit = by;
    return dt;
}

void Simulation::BuildLevelNeighbours() {
    BuildNeighbours(particles, domain, particles.x, kernel.Support(), grid);
    ComputeNumberDensity(kernel, grid, particles, particles.x, particles.n);
}

void Simulation::BuildStepNeighbours(Real dt) {
    const Real skin = NeighbourSkin(settings, ref.d0, dt);
    BuildNeighbours(particles, domain, particles.x, kernel.Support() + skin, grid);
}

void Simulation::PlaceWalls(Real t) {
    for (std::size_t k = 0; k < settings.walls.size() && k < wallPoints0.size(); ++k) {
        WallPolyline& w = settings.walls[k];
        if (!w.motion.Moves()) continue;
        const Vec2 d = wallPaths[k].Displacement(t);
        for (std::size_t q = 0; q < w.points.size(); ++q) w.points[q] = wallPoints0[k][q] + d;
    }
}

void Simulation::MoveWalls(Real t0, Real dt) {
    for (std::size_t k = 0; k < settings.walls.size(); ++k) {
        if (!settings.walls[k].motion.Moves()) continue;
        const Vec2 step = wallPaths[k].Displacement(t0 + dt) - wallPaths[k].Displacement(t0);
        const Vec2 u = step / dt;
        const auto wall = static_cast<std::int32_t>(k);
#pragma omp parallel for schedule(static)
        for (std::size_t i = 0; i < particles.Size(); ++i) {
            if (particles.group[i] != wall) continue;
            if (!IsWallType(particles.type[i]) && !IsDummyType(particles.type[i])) continue;
            particles.x[i] += step;
            particles.u[i] = u;
        }
    }
    PlaceWalls(t0 + dt);
}

void Simulation::SetInletNormals() {
    const auto blocks = static_cast<std::int32_t>(settings.fluidBlocks.size());
    for (std::size_t i = 0; i < particles.Size(); ++i) {
        if (!IsInflowType(particles.type[i])) continue;
        const auto k = static_cast<std::size_t>(particles.group[i] - blocks);
        if (k < settings.inlets.size()) particles.normal[i] = settings.inlets[k].Normal();
    }
}

void Simulation::AdvanceInlets(Real t0, Real dt) {
    if (settings.inlets.empty()) return;
    const Real d0 = ref.d0;
    const Real back = InletLayers(kernel.Support(), d0) * d0;
    const double v0 = double(d0) * double(d0), rho0 = settings.fluid.rho0;
    const Vec2 g = settings.fluid.gravity;
    const std::size_t n = particles.Size();
    const std::size_t K = particles.Classes();
    if (K > 0 && ctr.classInflow.size() < K) ctr.classInflow.resize(K, 0);
    double brought = 0, broughtBuoyant = 0;  // J/m, KE + PE and KE + PE_b of the new fluid
    for (std::size_t k = 0; k < settings.inlets.size(); ++k) {
        const InletSettings& in = settings.inlets[k];
        const Real move = in.Displacement(t0 + dt, d0) - in.Displacement(t0, d0);
        const Vec2 nrm = in.Normal();
        const Vec2 u = (move / dt) * nrm;
        const std::int32_t group = InletGroup(settings, k);
        for (std::size_t i = 0; i < n; ++i) {
            if (!IsInflowType(particles.type[i]) || particles.group[i] != group) continue;
            particles.x[i] += move * nrm;
            particles.u[i] = u;
            if ((particles.x[i] - in.a).dot(nrm) < 0) continue;
            particles.type[i] = static_cast<std::uint8_t>(ParticleType::Fluid);
            ++ctr.inflowParticles;
            ctr.sedimentInflow += static_cast<Real>(v0 * particles.c[i]);
            for (std::size_t q = 0; q < K; ++q)
                ctr.classInflow[q] += static_cast<Real>(v0 * particles.cClass[q][i]);
            const Vec2 x = particles.x[i];
            const double m = v0 * double(particles.rho[i]);
            const double gx = double(g.x()) * double(x.x()) + double(g.y()) * double(x.y());
            const double ke = 0.5 * m * double(u.squaredNorm());
            brought += ke - m * gx;
            broughtBuoyant += ke - v0 * (double(particles.rho[i]) - rho0) * gx;
            AddInletParticle(settings, k, x - back * nrm, particles);
            particles.u.back() = u;
        }
    }
    ctr.energy.other -= static_cast<Real>(brought);
    ctr.energy.otherBuoyant -= static_cast<Real>(broughtBuoyant);
}

void Simulation::WrapPeriodic(MechanicalEnergy& before) {
    const double v0 = double(ref.d0) * double(ref.d0), rho0 = settings.fluid.rho0;
    const Vec2 g = settings.fluid.gravity;
    double dPe = 0, dBuoyant = 0;
    for (std::size_t i = 0; i < particles.Size(); ++i) {
        if (!IsFluidType(particles.type[i])) continue;
        const Vec2 shift = domain.Wrap(particles.x[i]);
        if (shift.isZero(0)) continue;
        const double gs = double(g.x()) * double(shift.x()) + double(g.y()) * double(shift.y());
        dPe -= v0 * double(particles.rho[i]) * gs;
        dBuoyant -= v0 * (double(particles.rho[i]) - rho0) * gs;
    }
    ctr.energy.potential0 += static_cast<Real>(dPe);
    ctr.energy.buoyant0 += static_cast<Real>(dBuoyant);
    before.potential += dPe;
    before.buoyant += dBuoyant;
}

StepStatus Simulation::Step(Real dtCap) {
    timers.begun = Stage::Count;
    nonFiniteStage = Stage::Count;
    // The first stage after which a measure of the state is non-finite (blow-up messages).
    const auto watch = [&](double measure, Stage stage) {
        if (nonFiniteStage == Stage::Count && !std::isfinite(measure)) nonFiniteStage = stage;
    };
    StepLimit limit = StepLimit::MaxDt;
    const Real stable = StableTimeStep(&limit, &stepSpeed);
    const Real dt = EvenOut(stable, dtCap);
    if (dt < settings.time.minDt && !(dtCap > 0 && dtCap < settings.time.minDt))
        return TimeStepTooSmall;
    const bool turbulent = settings.turbulence.model != TurbulenceModelKind::None;
    const bool hadFluid = NumFluid() > 0;
    {
        StageTimer t(timers, Stage::Neighbours);
        MoveWalls(ctr.time, dt);
        AdvanceInlets(ctr.time, dt);
        BuildStepNeighbours(dt);
    }
    const StageContext ctx = Context();
    {
        StageTimer t(timers, Stage::Diagnostics);
        projection.MeasureLevelN(ctx, particles);
    }
    if (turbulent) {
        StageTimer t(timers, Stage::Turbulence);
        turbulence->Advance(ctx, particles, dt, projection.WallViscosity());
    }
    sediment.BeginStep(particles);
    uLevelN = particles.u;  // u^n, for the projection's work below
    {
        StageTimer t(timers, Stage::Predict);
        projection.Predict(ctx, ref, particles, dt, turbulent);
    }
    // The energy budget (energy_budget.h) only reads the state: a few serial O(N) passes.
    EnergyCounters& energy = ctr.energy;
    const Vec2 g = settings.fluid.gravity;
    const PredictorEnergy predicted =
        MeasurePredictor(particles, projection.PredictedVelocities(),
                         projection.InterfaceAcceleration(), ref.d0, g, dt);
    watch(predicted.kineticStar, turbulent ? Stage::Turbulence : Stage::Predict);
    energy.viscous +=
        static_cast<Real>(predicted.gravity - predicted.dKinetic - predicted.interface);
    energy.other += static_cast<Real>(predicted.interface);
    energy.otherBuoyant += static_cast<Real>(predicted.interface);
    energy.gravity += static_cast<Real>(predicted.gravity);
    {
        StageTimer t(timers, Stage::PpeAssembly);
        projection.Assemble(ctx, ref, particles, dt);
    }
    {
        StageTimer t(timers, Stage::PpeSolve);
        const PpeReport r = projection.Solve(settings, particles, freshCaches);
        freshCaches = dtCap > 0 && dt == dtCap;  // a stop: where a run may end and resume
        ctr.lastIterations = r.iterations;
        ctr.lastResidual = r.residual;
        ctr.lastConverged = r.converged;
        watch(r.residual, Stage::PpeSolve);
    }
    {
        StageTimer t(timers, Stage::Correct);
        projection.Correct(ctx, particles, dt);
    }
    MechanicalEnergy before = MechanicalEnergyNow();
    watch(before.Total(), Stage::Correct);
    energy.pressure += static_cast<Real>(predicted.kineticStar - before.kinetic);
    energy.projectionBuoyant += static_cast<Real>(MeasureProjectionBuoyant(
        particles, uLevelN, projection.PredictedVelocities(), ref.d0, g, settings.fluid.rho0, dt));
    // Adds what the stage just run took out of KE + PE to `term` and out of KE + PE_b to
    // `buoyantTerm`.
    const auto removed = [&](Real& term, Real& buoyantTerm) {
        const MechanicalEnergy after = MechanicalEnergyNow();
        term += static_cast<Real>(before.Total() - after.Total());
        buoyantTerm +=
            static_cast<Real>((before.kinetic + before.buoyant) - (after.kinetic + after.buoyant));
        before = after;
    };
    {
        StageTimer t(timers, Stage::Stabilise);
        stabilisation.Apply(ctx, domain, projection.PredictedPositions(), particles, dt,
                            [&](StabilisationPart part) {
                                if (part == StabilisationPart::Ds) {
                                    removed(energy.ds, energy.dsBuoyant);
                                } else if (part == StabilisationPart::Shifting) {
                                    removed(energy.shifting, energy.shiftingBuoyant);
                                } else {
                                    removed(energy.other, energy.otherBuoyant);
                                }
                            });
    }
    watch(before.Total(), Stage::Stabilise);
    if (domain.periodic.Any()) WrapPeriodic(before);
    if (sediment.Active()) {
        StageTimer t(timers, Stage::Sediment);
        sediment.Advance(ctx, particles, dt);
        ctr.sedimentRetired = RetiredVolume();
        removed(energy.sediment, energy.sedimentBuoyant);
        watch(before.Total(), Stage::Sediment);
    }
    const StepStatus status = Verdict(hadFluid);
    ctr.time += dt;
    ++ctr.step;
    ctr.lastDt = dt;
    // Steps evened out towards a stop stay within a few per cent of the limit and count as
    // its; a step cut to under half of it counts as the stop's.
    stepLimits.Add(dt < Real(0.5) * stable ? StepLimit::Stop : limit, dt);
    TrackFrontPassage();
    return status;
}

StepStatus Simulation::Verdict(bool hadFluid) const {
    StepStatus status = StepOk;
    // The Krylov solver's own verdict (cap reached or breakdown), confirmed by the true
    // residual (which may exceed the tolerance by rounding when the solver succeeded).
    if (!ctr.lastConverged && ctr.lastResidual > settings.pressure.tolerance)
        status |= PressureNotConverged;
    if (!FluidFinite(particles)) status |= NonFinite;
    if (hadFluid && NumFluid() == 0) status |= FluidLost;
    return status;
}

Diagnostics Simulation::Diagnose() {
    // The sediment budget's reference: what the lineage started with and what inlets brought.
    std::vector<Real> classReference = ctr.classInitial;
    for (std::size_t k = 0; k < classReference.size() && k < ctr.classInflow.size(); ++k)
        classReference[k] += ctr.classInflow[k];
    Diagnostics d =
        Measure(ProbeCtx(), ctr.sedimentInitial + ctr.sedimentInflow, particles, classReference);
    if (!settings.inlets.empty() || !settings.outlets.empty()) {
        // The volume budget (m^2, per metre): fluid now = the blocks' fluid + inflow - outflow.
        const auto blocks = static_cast<std::int32_t>(settings.fluidBlocks.size());
        std::int64_t initial = 0, retired = 0, fluid = 0;
        for (std::size_t i = 0; i < particles.Size(); ++i) {
            const bool isFluid = IsFluidType(particles.type[i]);
            const bool isRetired = particles.Type(i) == ParticleType::Retired;
            fluid += isFluid;
            retired += isRetired;
            initial += (isFluid || isRetired) && particles.group[i] < blocks;
        }
        const Real v0 = ref.d0 * ref.d0;
        d.openBoundary = {
            {"inflow_volume", static_cast<Real>(ctr.inflowParticles) * v0},
            {"outflow_volume", static_cast<Real>(retired) * v0},
            {"volume_error",
             static_cast<Real>(fluid - (initial + ctr.inflowParticles - retired)) * v0},
            {"sediment_inflow", ctr.sedimentInflow}};
    }
    d.time = ctr.time;
    d.step = ctr.step;
    d.dt = ctr.lastDt;
    d.ppeIterations = ctr.lastIterations;
    d.ppeResidual = ctr.lastResidual;
    return d;
}

void Simulation::TrackFrontPassage() {
    if (ctr.frontPassTime >= 0) return;
    if (FrontReachedReference(ProbeCtx(), particles, grid)) ctr.frontPassTime = ctr.time;
}

std::uint64_t Simulation::StateHash() const {
    std::uint64_t h = 1469598103934665603ull;
    auto mix = [&](const void* data, std::size_t bytes) {
        const auto* c = static_cast<const unsigned char*>(data);
        for (std::size_t k = 0; k < bytes; ++k) {
            h ^= c[k];
            h *= 1099511628211ull;
        }
    };
    mix(&ctr.time, sizeof(ctr.time));
    mix(&ctr.step, sizeof(ctr.step));
    mix(&ctr.lastDt, sizeof(ctr.lastDt));
    mix(&ctr.sedimentInitial, sizeof(ctr.sedimentInitial));
    mix(&ctr.sedimentRetired, sizeof(ctr.sedimentRetired));
    // Only once set, so states from before this counter existed keep their hash.
    if (ctr.frontPassTime >= 0) mix(&ctr.frontPassTime, sizeof(ctr.frontPassTime));
    if (!ctr.classInitial.empty())
        mix(ctr.classInitial.data(), ctr.classInitial.size() * sizeof(Real));
    // Only once an inlet has made fluid, so states without inflow keep their hash.
    if (ctr.inflowParticles > 0) {
        mix(&ctr.inflowParticles, sizeof(ctr.inflowParticles));
        mix(&ctr.sedimentInflow, sizeof(ctr.sedimentInflow));
        if (!ctr.classInflow.empty())
            mix(ctr.classInflow.data(), ctr.classInflow.size() * sizeof(Real));
    }
    auto& self = const_cast<ParticleArrays&>(particles);
    for (const FieldInfo& f : self.Fields()) {
        if (f.kind != FieldKind::State) continue;
        std::visit([&](auto* v) { mix(v->data(), v->size() * sizeof((*v)[0])); }, f.data);
    }
    return h;
}

}  // namespace nigori

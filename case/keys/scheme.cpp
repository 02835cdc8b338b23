/// [scheme]: the enhancements of ISPH-HS-HL-ECS-GC-DS, dynamic stabilisation, particle shifting
/// and the density relaxation of the pressure source.
#include "case/keys/builders.h"
#include "case/keys/tables.h"

namespace nigori::casekeys {

void AddSchemeKeys(std::vector<KeyDef>& keys) {
    keys.push_back(Flag("scheme.hs", "higher-order source (false: density-invariant Shao-Lo)",
                        NIGORI_FIELD(c.sim.scheme.hs)));
    keys.push_back(
        Flag("scheme.ecs", "error-compensating source terms", NIGORI_FIELD(c.sim.scheme.ecs)));
    keys.push_back(Flag("scheme.hl", "higher-order Laplacian (false: Shao-Lo Laplacian)",
                        NIGORI_FIELD(c.sim.scheme.hl)));
    keys.push_back(Flag("scheme.gc", "gradient correction of the pressure gradient",
                        NIGORI_FIELD(c.sim.scheme.gc)));
    keys.push_back(Flag("scheme.ds", "dynamic stabilisation", NIGORI_FIELD(c.sim.scheme.ds)));
    keys.push_back(Choice<HlKappa>(
        "scheme.hl_kappa", "HL normalisation: consistent (kappa = 1/2) or unnormalised (kappa = 1)",
        {{"consistent", HlKappa::Consistent}, {"unnormalised", HlKappa::Unnormalised}},
        NIGORI_FIELD(c.sim.scheme.hlKappa)));
    keys.push_back(Number("scheme.ds_coefficient", "", AtLeast(0),
                          "dynamic stabilisation coefficient C_DS; 0: automatic (1 / n0w)",
                          NIGORI_FIELD(c.sim.scheme.dsCoefficient)));
    keys.push_back(
        Number("scheme.ds_threshold", "", Interval(0, true, 1, false),
               "dynamic stabilisation distance d_DS / d0; 0: automatic (0.9, not tied to the "
               "cfl: 1 - cfl made DS stronger the smaller the step)",
               NIGORI_FIELD(c.sim.scheme.dsThreshold)));
    keys.push_back(Choice<DsZone>(
        "scheme.ds_zone",
        "where DS acts: boundaries (near the free surface, as free_surface, and within one "
        "kernel support of a wall; shifting holds the interior), free_surface (flagged "
        "particles and the two kernel supports below them) or everywhere",
        {{"everywhere", DsZone::Everywhere},
         {"free_surface", DsZone::FreeSurface},
         {"boundaries", DsZone::Boundaries}},
        NIGORI_FIELD(c.sim.scheme.dsZone)));
    const Options<FeedbackTime> feedbackTimes = {
        {"step", FeedbackTime::Step}, {"fixed", FeedbackTime::Fixed}, {"flow", FeedbackTime::Flow}};
    keys.push_back(Choice<FeedbackTime>(
        "scheme.ds_time",
        "time scale tau of DS's kick C_DS delta / (2 tau): step (tau = dt, Tsuruta et al. "
        "2013; a spring of stiffness C_DS / dt^2, stiffer the smaller the step), fixed (tau "
        "= min(time.max_dt, time.gravity_number sqrt(d0 / |g|)), the same spring for any dt; a "
        "study option: flows whose steps are far below tau blow up with it) or flow (tau also "
        "at most scheme.feedback_cfl d0 / max|u|)",
        feedbackTimes, NIGORI_FIELD(c.sim.scheme.dsTime)));
    keys.push_back(Choice<FeedbackTime>(
        "scheme.density_time",
        "time scale tau of the PPE's density-error terms, the relaxation gamma eps / tau^2 "
        "and ECS's |Dn/Dt| eps / (n0 tau): step (tau = dt; springs that stiffen as dt "
        "shrinks), fixed or flow (tau as for scheme.ds_time; study options, as those are)",
        feedbackTimes, NIGORI_FIELD(c.sim.scheme.densityTime)));
    keys.push_back(Number("scheme.feedback_cfl", "", Interval(0, false, 0.5, true),
                          "the cfl whose step is tau of ds_time / density_time = flow: tau = "
                          "min(fixed's tau, feedback_cfl d0 / max|u|), never below dt, so "
                          "the feedbacks do not depend on time.cfl up to feedback_cfl",
                          NIGORI_FIELD(c.sim.scheme.feedbackCfl)));
    keys.push_back(Choice<PairDensity>(
        "scheme.pair_density",
        "density of a particle pair in the PPE, the pressure gradient and the wall pressure: "
        "path (the average along the pair of the nearest-particle density, walls taking their "
        "nearest fluid's: a layered fluid at rest stays at rest however sharp its interface) or "
        "mean ((rho_i + rho_j) / 2, walls the Shepard average of their fluid)",
        {{"path", PairDensity::Path}, {"mean", PairDensity::Mean}},
        NIGORI_FIELD(c.sim.scheme.pairDensity)));
    keys.push_back(Number("scheme.pair_density_threshold", "", AtLeast(0),
                          "|rho_i - rho_j| / rho0 from which a pair takes the path density "
                          "(scheme.pair_density = path); closer pairs take the mean",
                          NIGORI_FIELD(c.sim.scheme.pairDensityThreshold)));
    keys.push_back(Choice<WallVelocity>(
        "scheme.wall_velocity",
        "velocity of a no-slip wall's particles in the viscous term: ghost (Adami et al. "
        "2012: 2 u_w minus the Shepard-averaged fluid velocity, wall and dummy layers) or "
        "at_rest (the wall layer at the wall's velocity, dummies left out)",
        {{"ghost", WallVelocity::Ghost}, {"at_rest", WallVelocity::AtRest}},
        NIGORI_FIELD(c.sim.scheme.wallVelocity)));
    keys.push_back(Choice<ViscousScale>(
        "scheme.viscous_scale",
        "scale of the laminar viscous Laplacian: none (the kernel's continuous normalisation, "
        "4 % weak on the lattice at every spacing at h = 1.2 d0), local (each pair by 2 / "
        "(lambda_i + "
        "lambda_j), lambda_i the particle's own Laplacian of |r|^2/4, at least the lattice's: "
        "exact for quadratic profiles on the lattice and once shifting has disordered it), "
        "lattice (divided by the square lattice's lambda, 0.960 for HL at h = 1.2 d0, as MPS "
        "does)",
        {{"none", ViscousScale::None},
         {"local", ViscousScale::Local},
         {"lattice", ViscousScale::Lattice}},
        NIGORI_FIELD(c.sim.scheme.viscousScale)));
    keys.push_back(Flag("scheme.shifting",
                        "Fickian particle shifting after the projection (Lind et al. 2012), "
                        "alongside or instead of DS",
                        NIGORI_FIELD(c.sim.scheme.shifting)));
    keys.push_back(Number("scheme.shifting_coefficient", "", AtLeast(0),
                          "A of the shifting diffusivity D = A h U dt (U: scheme.shifting_speed)",
                          NIGORI_FIELD(c.sim.scheme.shiftingCoefficient)));
    keys.push_back(Choice<ShiftingSpeed>(
        "scheme.shifting_speed",
        "U of the shifting diffusivity D = A h U dt: max (the default: the fluid's max |u|, "
        "Xu et al. 2009; slow parts of a flow, such as the line where a density current's "
        "two streams meet, and stagnation points are shifted too), local (|u_i|, Skillen et "
        "al. 2013; fluid at rest is not shifted) or strain (h |S_i|, the local strain rate: "
        "the same in every frame, largest in shear layers; a study option)",
        {{"local", ShiftingSpeed::Local},
         {"max", ShiftingSpeed::Max},
         {"strain", ShiftingSpeed::Strain}},
        NIGORI_FIELD(c.sim.scheme.shiftingSpeed)));
    keys.push_back(Number("scheme.shifting_max", "", Interval(0, false, 1, true),
                          "cap on a particle's shift per step, as a fraction of d0",
                          NIGORI_FIELD(c.sim.scheme.shiftingMax)));
    keys.push_back(Number("scheme.interface_viscosity", "", AtLeast(0),
                          "alpha of the viscosity nu_I = alpha sqrt(g (drho / rho0) d0^3) that "
                          "fluid particles beside a density difference drho (the largest to a "
                          "fluid neighbour) add, pair by pair in the Morris form: it damps the "
                          "particle-scale oscillation of a sharp density jump's rows, vanishes "
                          "in water of one density and as d0^1.5 at a jump; under k-epsilon only "
                          "what the eddy viscosity lacks of nu_I is added; 0 turns it off",
                          NIGORI_FIELD(c.sim.scheme.interfaceViscosity)));
    keys.push_back(Number("scheme.list_skin", "", Interval(0, true, 4, true),
                          "extra radius of the neighbour lists, in d0: changes only the order "
                          "of each particle's sums (round-off), so runs that differ in it are "
                          "members of one ensemble (tools/study-lock --members); a little "
                          "slower, and a list's memory grows with (r_e + skin)^2",
                          NIGORI_FIELD(c.sim.scheme.listSkin)));
    keys.push_back(Choice<ShiftingInterface>(
        "scheme.shifting_interface",
        "shifting across a sharp density interface: tangential (its interface-normal part is "
        "removed, so shifting does not mix density) or full",
        {{"tangential", ShiftingInterface::Tangential}, {"full", ShiftingInterface::Full}},
        NIGORI_FIELD(c.sim.scheme.shiftingInterface)));
    keys.push_back(Choice<ShiftingSurface>(
        "scheme.shifting_surface",
        "what shifting does to particles flagged free-surface: fixed (not shifted; their "
        "neighbours shift along the surface) or tangential (shifted along the surface, Lind et "
        "al. 2012; runs a surge tip ahead)",
        {{"fixed", ShiftingSurface::Fixed}, {"tangential", ShiftingSurface::Tangential}},
        NIGORI_FIELD(c.sim.scheme.shiftingSurface)));
    keys.push_back(Number("scheme.shifting_interface_threshold", "", AtLeast(0),
                          "|grad rho| h / rho0 from which a density interface counts as sharp "
                          "for scheme.shifting_interface",
                          NIGORI_FIELD(c.sim.scheme.shiftingInterfaceThreshold)));
    keys.push_back(Choice<ShiftingVelocity>(
        "scheme.shifting_velocity",
        "what shifting does to u: interfaces_carried (u_i += (dr_i . grad) u_i with the GC "
        "gradient, except where the density varies in the interior, |grad rho| h > "
        "shifting_interface_threshold rho0 away from the free surface and the walls, where u is "
        "carried as C is: a stable sheared interface keeps its particles on their side), "
        "taylor (the correction everywhere; the default before 2026-12-25) or carried (u moves "
        "with the particle everywhere; a study option: it runs the dam-break surge ahead)",
        {{"interfaces_carried", ShiftingVelocity::InterfacesCarried},
         {"taylor", ShiftingVelocity::Taylor},
         {"carried", ShiftingVelocity::Carried}},
        NIGORI_FIELD(c.sim.scheme.shiftingVelocity)));
    keys.push_back(Choice<ShiftingConcentration>(
        "scheme.shifting_concentration",
        "what shifting does to C: taylor (C_i += dr_i . grad C_i, rescaled so that the "
        "sediment total is unchanged; rho follows) or carried (C moves with the particle)",
        {{"taylor", ShiftingConcentration::Taylor}, {"carried", ShiftingConcentration::Carried}},
        NIGORI_FIELD(c.sim.scheme.shiftingConcentration)));
    keys.push_back(Number("scheme.density_relaxation", "", Interval(0, true, 1, true),
                          "gamma of the density-invariance term gamma (n* - n0) / (n0 dt^2) added "
                          "to the HS source of fluid rows; 0: pure HS + ECS",
                          NIGORI_FIELD(c.sim.scheme.densityRelaxation)));
    keys.push_back(Choice<RelaxationTarget>(
        "scheme.relaxation_target",
        "what the density relaxation moves: velocity (its pressure is part of p, Asai et al. "
        "2012; the particles keep the correction's momentum) or position (its pressure is "
        "solved apart with the same matrix and moves the positions alone, dr = -dt^2 grad "
        "p_r / rho, as in Hu & Adams 2007; one more PPE solve a step; a study option)",
        {{"velocity", RelaxationTarget::Velocity}, {"position", RelaxationTarget::Position}},
        NIGORI_FIELD(c.sim.scheme.relaxationTarget)));
}

}  // namespace nigori::casekeys

#pragma once
/// cereal serialisation of SimulationCounters (checkpoint payload). Format version 1 stored
/// the members up to sedimentRetired; version 2 adds frontPassTime (a version-1 state has
/// none: -1, the front is looked for again); version 3 adds the energy budget (EnergyCounters,
/// energy_budget.h: the seven terms, PE0, KE0, buoyant PE0, since; a version-1 or -2 state has
/// none: since = -1, and Simulation::Restore starts the budget at the restored state); version
/// 4 adds the buoyant work of DS, shifting, the wall guard and the sediment stage after since
/// (a version-3 state has the other terms but not these, so its budget is started again at the
/// restored state as well: every column of energy.csv then counts from one time); version 5
/// adds classInitial, the sediment budget reference of each grain-size class (a version-4
/// state has one grain size: none); version 6 adds the inlets' counters (inflowParticles,
/// sedimentInflow, classInflow; a version-5 state had no inlet: zero); version 7 adds the
/// projection's buoyant work to the energy counters (a version-4 to -6 state has none: NaN,
/// and Simulation::Restore books the buoyant budget error of the restored state to it, which
/// is the projection's work to the time error of the move).
///
/// Every member is stored, with fixed-width types (int as i32, bool as u8). A member added
/// to SimulationCounters must be added here as well (and CheckpointFormatVersion bumped,
/// with old versions still decoded; checkpoint_format.h): the static_assert below counts the
/// members so that this cannot be forgotten.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <utility>

#include "core/simulation.h"

namespace nigori {

namespace detail {

/// Converts to anything: counts the members of an aggregate by brace initialisation.
struct AnyMember {
    template <class T>
    operator T() const;  // never defined; unevaluated use only
};

template <class T, std::size_t... I>
constexpr bool BraceConstructible(std::index_sequence<I...>) {
    return requires { T{(static_cast<void>(I), AnyMember{})...}; };
}

/// Number of members of the aggregate T (the largest N with T{a1, ..., aN} valid).
template <class T, std::size_t N = 0>
constexpr std::size_t MemberCount() {
    if constexpr (BraceConstructible<T>(std::make_index_sequence<N + 1>{})) {
        return MemberCount<T, N + 1>();
    } else {
        return N;
    }
}

}  // namespace detail

static_assert(detail::MemberCount<SimulationCounters>() == 14,
              "SimulationCounters gained or lost a member: store it in save()/load() of "
              "replay/counters_archive.h, bump CheckpointFormatVersion and keep decoding the "
              "old version (replay/checkpoint_format.h), then update this count");

static_assert(detail::MemberCount<EnergyCounters>() == 16,
              "EnergyCounters gained or lost a member: store it in save()/load() of "
              "replay/counters_archive.h, bump CheckpointFormatVersion and keep decoding the "
              "old version (replay/checkpoint_format.h), then update this count");

template <class Archive>
void save(Archive& ar, const EnergyCounters& e) {
    ar(e.viscous, e.ds, e.shifting, e.other, e.pressure, e.sediment, e.gravity, e.potential0,
       e.kinetic0, e.buoyant0, e.since, e.dsBuoyant, e.shiftingBuoyant, e.otherBuoyant,
       e.sedimentBuoyant, e.projectionBuoyant);
}

/// Reads the energy counters of a payload of format version 3 or later.
template <class Archive>
void LoadEnergyCounters(Archive& ar, EnergyCounters& e, std::uint32_t version) {
    ar(e.viscous, e.ds, e.shifting, e.other, e.pressure, e.sediment, e.gravity, e.potential0,
       e.kinetic0, e.buoyant0, e.since);
    if (version >= 4) {
        ar(e.dsBuoyant, e.shiftingBuoyant, e.otherBuoyant, e.sedimentBuoyant);
        e.projectionBuoyant = std::numeric_limits<Real>::quiet_NaN();
        if (version >= 7) ar(e.projectionBuoyant);
    } else {
        e = EnergyCounters{};
        e.since = -1;  // no buoyant work stored: Simulation::Restore starts the budget again
    }
}

template <class Archive>
void save(Archive& ar, const SimulationCounters& c) {
    ar(c.time, c.step, c.lastDt, static_cast<std::int32_t>(c.lastIterations), c.lastResidual,
       static_cast<std::uint8_t>(c.lastConverged ? 1 : 0), c.sedimentInitial, c.sedimentRetired,
       c.frontPassTime, c.energy);
    ar(static_cast<std::uint64_t>(c.classInitial.size()));
    for (const Real v : c.classInitial) ar(v);
    ar(c.inflowParticles, c.sedimentInflow, static_cast<std::uint64_t>(c.classInflow.size()));
    for (const Real v : c.classInflow) ar(v);
}

/// Reads a count of grain classes and that many values (a damaged payload's count is refused).
template <class Archive>
void LoadClassValues(Archive& ar, std::vector<Real>& values) {
    std::uint64_t classes = 0;
    ar(classes);
    // A case has at most a few dozen classes; a larger count is a damaged payload.
    if (classes > 4096) throw std::runtime_error("counters: implausible grain-class count");
    values.resize(static_cast<std::size_t>(classes));
    for (Real& v : values) ar(v);
}

/// Reads the counters of a payload of format version `version` (1 to 7).
template <class Archive>
void LoadCounters(Archive& ar, SimulationCounters& c, std::uint32_t version) {
    std::int32_t iterations = 0;
    std::uint8_t converged = 0;
    ar(c.time, c.step, c.lastDt, iterations, c.lastResidual, converged, c.sedimentInitial,
       c.sedimentRetired);
    c.frontPassTime = -1;
    if (version >= 2) ar(c.frontPassTime);
    c.energy = EnergyCounters{};
    c.energy.since = -1;  // no budget stored: Simulation::Restore starts one
    if (version >= 3) LoadEnergyCounters(ar, c.energy, version);
    c.classInitial.clear();
    if (version >= 5) LoadClassValues(ar, c.classInitial);
    c.inflowParticles = 0;
    c.sedimentInflow = 0;
    c.classInflow.clear();
    if (version >= 6) {
        ar(c.inflowParticles, c.sedimentInflow);
        LoadClassValues(ar, c.classInflow);
        if (c.inflowParticles < 0) throw std::runtime_error("counters: negative inflow count");
    }
    if (converged > 1) throw std::runtime_error("counters: lastConverged is not 0 or 1");
    c.lastIterations = iterations;
    c.lastConverged = converged == 1;
}

}  // namespace nigori

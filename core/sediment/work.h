#pragma once
/// Scratch of the sediment stage, shared by the transport stage and the settling models.
#include <cstdint>
#include <vector>

#include "core/base.h"

namespace nigori {

/// Everything the sediment stage keeps between calls (scratch only; no state).
struct SedimentWork {
    std::vector<Vec2> us0;             ///< unhindered settling velocity
    std::vector<Real> hind;            ///< C (1 - C)^n (Model-2 flux function / |u_s0|)
    std::vector<Real> pairT;           ///< volume rate into i per list entry
    std::vector<Real> outflow, scale;  ///< limiter
    std::vector<Real> wallT;           ///< net (<= 0) transfer of each fluid particle to the bed
    std::vector<Real> wallPos;         ///< sum of its accepting pair terms (the shares' base)
    std::vector<Real> dVol;            ///< m^2/s, net volume rate into each fluid particle
    std::vector<Real> depRate;         ///< m^2/s, deposition rate into each wall/dummy
    std::vector<Real> pick;            ///< m^2, picked-up volume of each wall particle
    std::vector<Real> sumW;            ///< Shepard denominator of each wall particle
    std::vector<Vec2> acc;             ///< raw / Shepard-averaged acceleration
    std::vector<Real> cOld;
    std::vector<std::int32_t> owner;  ///< wall particle that stores a dummy's deposit

    // Grain-size classes (set by SedimentStage while it advances one class of several;
    // empty / null for one grain size).
    std::vector<Real> classHind;  ///< 1, this class's hindrance factor H_k of each particle
    const std::vector<Real>* cTotal = nullptr;        ///< 1, total C at the step's start
    const std::vector<Real>* depositTotal = nullptr;  ///< m^3/m, total deposit at its start
};

}  // namespace nigori

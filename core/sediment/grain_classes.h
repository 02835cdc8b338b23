#pragma once
/// Grain-size classes (issue 16, turbidity.md): the classes a run carries, with every default
/// resolved, the log-normal distribution's equal-mass classes, and the hindered settling of a
/// polydisperse suspension.
#include <string>
#include <vector>

#include "core/settings.h"

namespace nigori {

/// One class with its density resolved (rho_s of the class, else sediment.rho_s).
struct GrainClass {
    std::string name;
    Real d = 0;         ///< m
    Real fraction = 1;  ///< 1, of every fluid block's sediment volume
    Real rhoS = 0;      ///< kg/m^3
};

/// The classes of s: sediment.classes with their densities, or one class {"", d50, 1, rho_s}
/// when none are given.
std::vector<GrainClass> GrainClasses(const SedimentSettings& s);

/// Whether the state carries class arrays (two or more classes). One class given explicitly
/// runs as one grain size of its d and rho_s.
inline bool HasClassArrays(const SedimentSettings& s) { return s.classes.size() >= 2; }

/// The settings of a run with a single class k: d50 and rho_s of class k (what the one-size
/// stages read), everything else as s.
SedimentSettings ClassSettings(const SedimentSettings& s, std::size_t k);

/// Classes of equal mass of the log-normal distribution with median d50 (m) and geometric
/// standard deviation sigmaG: class k (fine to coarse, named "c1" .. "cN") holds the mass
/// between the quantiles k/N and (k+1)/N and has the diameter of its middle quantile,
/// d50 sigmaG^z with Phi(z) = (k + 1/2)/N; fraction 1/N each, density rho_s.
std::vector<SedimentClass> LognormalClasses(Real d50, Real sigmaG, int classes);

/// The median diameter by mass (m) of a mixture of the classes' diameters d with masses m:
/// log-linear between the middles of the classes' cumulative mass, sorted by d (the smallest
/// or largest d beyond the first or last middle); NaN when the total mass is not positive.
Real MassMedianDiameter(const std::vector<Real>& d, const std::vector<Real>& m);

/// Hindered settling of a polydisperse suspension at one particle (issue 16): given each
/// class's single-grain speed w0[k] (m/s), volume fraction c[k] and density rhoS[k], the
/// factor H[k] (1) such that class k moves at H[k] w0[k] relative to the mixture.
/// Mlb: slip v_k = w0_k (1 - C)^(n-2) (rho_k - rho_mix) / (rho_k - rho_l), velocity
/// v_k - sum_j C_j v_j (Masliyah 1979; Lockett & Bassoon 1979), which for one class is the
/// Richardson-Zaki w0 (1 - C)^n. RichardsonZaki: H_k = (1 - C)^n of the total C.
/// C is clamped to [0, 1]; a class with w0 = 0 gets H = 0.
void HinderedFactors(HinderedLaw law, Real n, Real rhoL, const Real* w0, const Real* c,
                     const Real* rhoS, std::size_t classes, Real* h);

}  // namespace nigori

#pragma once
/// What a frame reads from the particle field registry: one scalar per particle of a named
/// field (vectors by their magnitude), its label and unit, value ranges and the spacing d0.
#include <string>
#include <vector>

#include "core/particles.h"

namespace nigori::render {

/// A field as a frame shows it.
struct ScalarField {
    std::string name;           ///< registry name, e.g. "velocity"
    std::string label;          ///< colour-bar label, e.g. "velocity magnitude |u|"
    std::string unit;           ///< for display, e.g. "m/s"; "" for dimensionless
    bool onWalls = false;       ///< the field lives on wall particles (deposit, shields)
    std::vector<float> values;  ///< one per particle
};

/// Names of the fields a frame can show: every registry field except position.
std::vector<std::string> DrawableFields();

/// Throws std::invalid_argument listing DrawableFields() if name is not one of them.
/// concentration_<class> and deposit_<class> (letters, digits and _) pass too: whether the
/// state has that class is for ExtractField to say.
void CheckDrawableField(const std::string& name);
/// Whether name has the form of a grain-size class's field (concentration_<c>, deposit_<c>).
bool IsClassFieldName(const std::string& name);

/// The named field of p (a Vec2 field by its magnitude). Throws like CheckDrawableField.
ScalarField ExtractField(const ParticleArrays& p, const std::string& name);

/// Smallest and largest value over the particles that carry the field (fluid, or walls for a
/// wall field); {0, 0} if there are none.
struct ValueRange {
    double lo = 0, hi = 1;
};
ValueRange FieldExtremes(const ParticleArrays& p, const ScalarField& f);

/// A colour-bar range for raw extremes: widened to round tick values, from 0 for fields that
/// are never negative (concentration, magnitudes, k, ...) and never empty.
ValueRange NiceRange(const std::string& field, ValueRange raw);

/// Tick values inside [lo, hi]: multiples of 1, 2 or 5 x 10^k, about `target` of them.
std::vector<double> Ticks(double lo, double hi, int target = 5);

/// Text of a tick value, with the decimals the tick step needs ("0.05", "1.5e+04", ...).
std::string TickLabel(double value, double step);

/// Unit as printed: "m^2/s" -> "m²/s", "1" -> "".
std::string PrettyUnit(const std::string& unit);

/// Initial lattice spacing d0 estimated from nearest-neighbour distances: the median over
/// wall and dummy particles (which stay on the lattice) if there are enough, else over the
/// fluid. 0 if p has fewer than two particles.
double EstimateSpacing(const ParticleArrays& p);

/// The deposit as a layer thickness (m): deposit / (d0 (1 - porosity)).
double DepositThickness(double deposit, double d0, double porosity);

/// Exaggeration that makes a deposit layer of largest thickness `maxThickness` about three
/// spacings thick: 1, 2 or 5 x 10^k, at least 1. 1 if there is no deposit.
double AutoDepositScale(double maxThickness, double d0);

/// Largest deposit layer thickness (m) over the wall particles of p.
double MaxDepositThickness(const ParticleArrays& p, double d0, double porosity);

}  // namespace nigori::render

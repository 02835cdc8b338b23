/// [particles]: the initial lattice and the kernel (a state table: see StateTables()).
#include "case/keys/builders.h"
#include "case/keys/tables.h"

namespace nigori::casekeys {

void AddParticlesKeys(std::vector<KeyDef>& keys) {
    keys.push_back(Number("particles.spacing", "m", GreaterThan(0),
                          "initial lattice spacing d0 of the particles",
                          NIGORI_FIELD(c.sim.particles.spacing)));
    keys.push_back(Number("particles.smoothing_ratio", "", Interval(1.0, true, 2.0, true),
                          "smoothing length over spacing, h / d0 (kernel support 2h)",
                          NIGORI_FIELD(c.sim.particles.smoothingRatio)));
}

}  // namespace nigori::casekeys

/// [physics]: body forces (FluidSettings::gravity).
#include "case/keys/builders.h"
#include "case/keys/tables.h"

namespace nigori::casekeys {

void AddPhysicsKeys(std::vector<KeyDef>& keys) {
    keys.push_back(Point("physics.gravity", "m/s^2", "gravitational acceleration [gx, gy]",
                         NIGORI_FIELD(c.sim.fluid.gravity)));
}

}  // namespace nigori::casekeys

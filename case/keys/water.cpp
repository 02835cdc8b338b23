/// [water]: the liquid's reference density and viscosity (FluidSettings).
#include "case/keys/builders.h"
#include "case/keys/tables.h"

namespace nigori::casekeys {

void AddWaterKeys(std::vector<KeyDef>& keys) {
    keys.push_back(Number("water.density", "kg/m^3", GreaterThan(0), "reference density rho0",
                          NIGORI_FIELD(c.sim.fluid.rho0)));
    keys.push_back(Number("water.viscosity", "m^2/s", AtLeast(0),
                          "kinematic viscosity nu (laminar)", NIGORI_FIELD(c.sim.fluid.nu)));
}

}  // namespace nigori::casekeys

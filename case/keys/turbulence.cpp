/// [turbulence]: the standard k-epsilon model with log-law wall functions.
#include "case/keys/builders.h"
#include "case/keys/tables.h"

namespace nigori::casekeys {

void AddTurbulenceKeys(std::vector<KeyDef>& keys) {
    keys.push_back(Choice<TurbulenceModelKind>(
        "turbulence.model", "none (laminar) or k_epsilon (standard k-epsilon, wall functions)",
        {{"none", TurbulenceModelKind::None}, {"k_epsilon", TurbulenceModelKind::KEpsilon}},
        NIGORI_FIELD(c.sim.turbulence.model)));
    keys.push_back(Number("turbulence.sigma_k", "", GreaterThan(0),
                          "sigma_k; also the turbulent Schmidt number of the sediment, "
                          "D = nu_t / sigma_k",
                          NIGORI_FIELD(c.sim.turbulence.sigmaK)));
    keys.push_back(Number("turbulence.sigma_epsilon", "", GreaterThan(0), "sigma_epsilon",
                          NIGORI_FIELD(c.sim.turbulence.sigmaEps)));
    keys.push_back(
        Number("turbulence.c_mu", "", GreaterThan(0), "C_mu", NIGORI_FIELD(c.sim.turbulence.cMu)));
    keys.push_back(Number("turbulence.c1", "", GreaterThan(0), "C_1epsilon",
                          NIGORI_FIELD(c.sim.turbulence.c1)));
    keys.push_back(Number("turbulence.c2", "", GreaterThan(1), "C_2epsilon",
                          NIGORI_FIELD(c.sim.turbulence.c2)));
    keys.push_back(Number("turbulence.k_initial", "m^2/s^2", GreaterThan(0),
                          "initial k of the fluid", NIGORI_FIELD(c.sim.turbulence.kInitial)));
    keys.push_back(Number("turbulence.epsilon_initial", "m^2/s^3", GreaterThan(0),
                          "initial epsilon of the fluid",
                          NIGORI_FIELD(c.sim.turbulence.epsInitial)));
    keys.push_back(Number("turbulence.k_min", "m^2/s^2", GreaterThan(0), "floor of k",
                          NIGORI_FIELD(c.sim.turbulence.kMin)));
    keys.push_back(Number("turbulence.epsilon_min", "m^2/s^3", GreaterThan(0), "floor of epsilon",
                          NIGORI_FIELD(c.sim.turbulence.epsMin)));
    keys.push_back(Flag("turbulence.realizability",
                        "Durbin's time-scale limit nu_t = C_mu k min(k/eps, 0.6/(sqrt(6) C_mu S))",
                        NIGORI_FIELD(c.sim.turbulence.realizability)));
    keys.push_back(Flag("turbulence.wall_functions",
                        "log-law k, epsilon and wall shear for fluid within one spacing of a wall",
                        NIGORI_FIELD(c.sim.turbulence.wallFunctions)));
    keys.push_back(Number("turbulence.kappa", "", GreaterThan(0),
                          "von Karman constant of the wall function",
                          NIGORI_FIELD(c.sim.turbulence.kappa)));
    keys.push_back(Number("turbulence.log_e", "", GreaterThan(1),
                          "smooth-wall constant E of the wall function",
                          NIGORI_FIELD(c.sim.turbulence.logE)));
}

}  // namespace nigori::casekeys

/// [free_surface]: which particles get the Dirichlet condition p = 0.
#include "case/keys/builders.h"
#include "case/keys/tables.h"

namespace nigori::casekeys {

void AddFreeSurfaceKeys(std::vector<KeyDef>& keys) {
    keys.push_back(Number("free_surface.beta", "", Interval(0, true, 1, false),
                          "free surface (Dirichlet) if n* < beta * n0; 0: automatic (0.97 for h "
                          "<= 1.3 d0, else 0.025 below a flat surface's second row: 0.95 at "
                          "h = 1.5 d0, 0.90 at 2 d0)",
                          NIGORI_FIELD(c.sim.freeSurface.beta)));
    keys.push_back(Integer("free_surface.min_neighbours", AtLeast(0),
                           "free surface (Dirichlet) if fewer non-dummy neighbours within 2h",
                           NIGORI_FIELD(c.sim.freeSurface.minNeighbours)));
}

}  // namespace nigori::casekeys

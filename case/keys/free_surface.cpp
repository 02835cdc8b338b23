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
    keys.push_back(Choice<SurfaceDetection>(
        "free_surface.detection",
        "which particles of n* < beta * n0 are free surface: asymmetric (those whose "
        "neighbours lie to one side, free_surface.asymmetry, beside another such particle, or "
        "whose n* is below beta_min * n0: a rarefied particle inside the fluid is not a "
        "surface) or number_density (every one, MPS)",
        {{"asymmetric", SurfaceDetection::Asymmetric},
         {"number_density", SurfaceDetection::NumberDensity}},
        NIGORI_FIELD(c.sim.freeSurface.detection)));
    keys.push_back(Number("free_surface.asymmetry", "", AtLeast(0),
                          "|sum_j (r_j - r_i) W_ij| / (n*_i d0) from which a particle of n* < "
                          "beta * n0 is free surface (detection = asymmetric); 0: automatic, 0.2 "
                          "of a flat surface's top row's (0.048 at h = 1.2 d0)",
                          NIGORI_FIELD(c.sim.freeSurface.asymmetry)));
    keys.push_back(Number("free_surface.beta_min", "", Interval(0, true, 1, false),
                          "n* / n0 below which a particle is free surface however its "
                          "neighbours lie (detection = asymmetric); 0: automatic, 0.9 of a flat "
                          "surface's top row's (0.728 at h = 1.2 d0)",
                          NIGORI_FIELD(c.sim.freeSurface.betaMin)));
}

}  // namespace nigori::casekeys

#pragma once
/// Suspended sediment (turbidity.md): settling models behind one interface chosen by name
/// (sediment.model = "none" | "model_1" | "model_2"), and the transport stage that uses them.
///
/// DC/Dt = -div(u_s C) + div(D grad C) + Q (paper eq. 1) on fluid particles. Transfers are
/// pairwise and antisymmetric, so sum V C + sum deposit is conserved to round-off; a
/// Kristof-style limiter keeps C >= 0; wall (bed) particles only accept (deposition) and give
/// back by pick-up only what was deposited on them.
///
/// core/sediment/: settling_model.h (interface, registry), pair_flux_model.h (the flux hook),
/// none.cpp, model_1.cpp, model_2.cpp (one per model), transport.h (the stage).
#include "sediment/settling_model.h"
#include "sediment/transport.h"

/// [time]: the end time and the limits of the time step.
#include <fmt/format.h>

#include "case/keys/builders.h"
#include "case/keys/tables.h"

namespace nigori::casekeys {

void AddTimeKeys(std::vector<KeyDef>& keys) {
    keys.push_back(Number("time.end", "s", GreaterThan(0), "simulated end time",
                          NIGORI_FIELD(c.sim.time.end)));
    keys.push_back(Number("time.cfl", "", Interval(0, false, 0.5, true),
                          "Courant number: dt <= cfl * d0 / max|u|", NIGORI_FIELD(c.sim.time.cfl)));
    keys.push_back(Number("time.max_dt", "s", GreaterThan(0),
                          "upper bound on the time step (the stability rules set it below that)",
                          NIGORI_FIELD(c.sim.time.maxDt)));
    KeyDef minDt = Number("time.min_dt", "s", GreaterThan(0),
                          "a time step below this stops the run", NIGORI_FIELD(c.sim.time.minDt));
    minDt.allowedText = "< time.max_dt";  // FinishTime
    keys.push_back(minDt);
    keys.push_back(Number("time.viscous_number", "", GreaterThan(0),
                          "viscous limit: dt <= viscous_number * h^2 / nu",
                          NIGORI_FIELD(c.sim.time.viscousNumber)));
    keys.push_back(Number("time.gravity_number", "", GreaterThan(0),
                          "free-surface limit: dt <= gravity_number * sqrt(d0 / |g|); still water "
                          "grows noise above about 0.11",
                          NIGORI_FIELD(c.sim.time.gravityNumber)));
}

void FinishTime(const Case& c, const KeyContext& ctx) {
    if (!(c.sim.time.minDt < c.sim.time.maxDt)) {
        ctx.Fail(ctx.Given("time.min_dt") ? "time.min_dt" : "time.max_dt",
                 fmt::format("time.min_dt ({}) must be less than time.max_dt ({})",
                             FormatReal(c.sim.time.minDt), FormatReal(c.sim.time.maxDt)));
    }
}

}  // namespace nigori::casekeys

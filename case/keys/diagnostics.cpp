/// [diagnostics]: what the outputs measure.
#include <fmt/format.h>

#include "case/keys/builders.h"
#include "case/keys/tables.h"

namespace nigori::casekeys {

void AddDiagnosticsKeys(std::vector<KeyDef>& keys) {
    keys.push_back(Number("diagnostics.front_reference_x", "m", Range{},
                          "reference point of the density-current front: t_f in OUT/front.csv "
                          "is the time since the first current_front probe reached it",
                          NIGORI_FIELD(c.sim.diagnostics.frontReferenceX)));
    KeyDef bin = Number("diagnostics.deposit_bin_width", "m", AtLeast(0),
                        "OUT/deposit.csv sums the deposit over bins of this width along x "
                        "(rows at the bin centres); 0: one row per wall particle",
                        NIGORI_FIELD(c.output.depositBinWidth));
    // Found by the case-file fuzzer: 1e-300 m overflowed the bin index in the writer, which
    // then looped until std::bad_alloc. A bin narrower than a particle holds one at most.
    bin.allowedText = "0 or >= particles.spacing";
    bin.check = [](const Case& c, std::size_t, const KeyValue& v) -> std::string {
        const Real w = std::get<Real>(v);
        if (w == 0 || w >= c.sim.particles.spacing) return "";
        return fmt::format(
            "{} m is narrower than particles.spacing = {} m, so a bin holds one bed particle at "
            "most: give 0 (one row per wall particle) or at least particles.spacing",
            w, c.sim.particles.spacing);
    };
    keys.push_back(std::move(bin));
}

}  // namespace nigori::casekeys

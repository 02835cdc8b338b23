/// [diagnostics]: what the outputs measure.
#include "case/keys/builders.h"
#include "case/keys/tables.h"

namespace nigori::casekeys {

void AddDiagnosticsKeys(std::vector<KeyDef>& keys) {
    keys.push_back(Number("diagnostics.front_reference_x", "m", Range{},
                          "reference point of the density-current front: t_f in OUT/front.csv "
                          "is the time since the first current_front probe reached it",
                          NIGORI_FIELD(c.sim.diagnostics.frontReferenceX)));
    keys.push_back(Number("diagnostics.deposit_bin_width", "m", AtLeast(0),
                          "OUT/deposit.csv sums the deposit over bins of this width along x "
                          "(rows at the bin centres); 0: one row per wall particle",
                          NIGORI_FIELD(c.output.depositBinWidth)));
}

}  // namespace nigori::casekeys

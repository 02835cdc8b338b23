#pragma once
/// Small analysis helpers shared by the verification tests.
#include <string>
#include <vector>

#include "core/base.h"

namespace nigori::testing {

/// Path of a case file in the source tree's cases/.
inline std::string CasePath(const char* name) {
    return std::string(NIGORI_SOURCE_DIR) + "/cases/" + name;
}

/// Least-squares slope of y(t).
inline Real Slope(const std::vector<Real>& t, const std::vector<Real>& y) {
    Real st = 0, sy = 0, stt = 0, sty = 0;
    const Real n = static_cast<Real>(t.size());
    for (std::size_t k = 0; k < t.size(); ++k) {
        st += t[k];
        sy += y[k];
        stt += t[k] * t[k];
        sty += t[k] * y[k];
    }
    return (n * sty - st * sy) / (n * stt - st * st);
}

}  // namespace nigori::testing

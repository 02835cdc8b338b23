// Grain-size classes: resolution, the log-normal discretisation, polydisperse hindrance.
#include "core/sediment/grain_classes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

namespace nigori {

std::vector<GrainClass> GrainClasses(const SedimentSettings& s) {
    std::vector<GrainClass> out;
    if (s.classes.empty()) {
        out.push_back({"", s.d50, 1, s.rhoS});
        return out;
    }
    for (const SedimentClass& c : s.classes)
        out.push_back({c.name, c.d, c.fraction, c.rhoS > 0 ? c.rhoS : s.rhoS});
    return out;
}

SedimentSettings ClassSettings(const SedimentSettings& s, std::size_t k) {
    SedimentSettings one = s;
    if (k < s.classes.size()) {
        one.d50 = s.classes[k].d;
        if (s.classes[k].rhoS > 0) one.rhoS = s.classes[k].rhoS;
    }
    return one;
}

namespace {

/// The standard normal quantile z with Phi(z) = q, 0 < q < 1 (bisection on erfc, to 1e-15).
Real NormalQuantile(Real q) {
    Real lo = -10, hi = 10;
    for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
        const Real mid = Real(0.5) * (lo + hi);
        const Real phi = Real(0.5) * std::erfc(-mid / std::sqrt(Real(2)));
        (phi < q ? lo : hi) = mid;
    }
    return Real(0.5) * (lo + hi);
}

}  // namespace

std::vector<SedimentClass> LognormalClasses(Real d50, Real sigmaG, int classes) {
    std::vector<SedimentClass> out;
    const int n = std::max(classes, 1);
    for (int k = 0; k < n; ++k) {
        const Real z = NormalQuantile((k + Real(0.5)) / n);
        SedimentClass c;
        c.name = "c" + std::to_string(k + 1);
        c.d = d50 * std::pow(sigmaG, z);
        c.fraction = Real(1) / n;
        out.push_back(c);
    }
    return out;
}

Real MassMedianDiameter(const std::vector<Real>& d, const std::vector<Real>& m) {
    std::vector<std::pair<Real, Real>> byD;
    Real total = 0;
    for (std::size_t k = 0; k < d.size() && k < m.size(); ++k) {
        byD.emplace_back(d[k], std::max(m[k], Real(0)));
        total += byD.back().second;
    }
    if (!(total > 0)) return std::numeric_limits<Real>::quiet_NaN();
    std::sort(byD.begin(), byD.end());
    Real below = 0, midPrev = 0;
    for (std::size_t k = 0; k < byD.size(); ++k) {
        const Real mid = (below + Real(0.5) * byD[k].second) / total;
        if (mid >= Real(0.5)) {
            if (k == 0) return byD[0].first;
            const Real t = (Real(0.5) - midPrev) / (mid - midPrev);
            return std::exp(std::log(byD[k - 1].first) +
                            t * (std::log(byD[k].first) - std::log(byD[k - 1].first)));
        }
        below += byD[k].second;
        midPrev = mid;
    }
    return byD.back().first;
}

void HinderedFactors(HinderedLaw law, Real n, Real rhoL, const Real* w0, const Real* c,
                     const Real* rhoS, std::size_t classes, Real* h) {
    Real total = 0, rhoMix = rhoL;
    for (std::size_t k = 0; k < classes; ++k) {
        const Real ck = std::clamp(c[k], Real(0), Real(1));
        total += ck;
        rhoMix += (rhoS[k] - rhoL) * ck;
    }
    total = std::min(total, Real(1));
    if (law == HinderedLaw::RichardsonZaki) {
        const Real f = std::pow(1 - total, n);
        for (std::size_t k = 0; k < classes; ++k) h[k] = w0[k] > 0 ? f : Real(0);
        return;
    }
    // Mlb: slips v_k, then v_k - sum_j C_j v_j; H_k = that / w0_k.
    const Real voidage = std::pow(1 - total, n - 2);
    Real flux = 0;  // sum_j C_j v_j, m/s
    for (std::size_t k = 0; k < classes; ++k) {
        const Real ck = std::clamp(c[k], Real(0), Real(1));
        const Real buoy = rhoS[k] != rhoL ? (rhoS[k] - rhoMix) / (rhoS[k] - rhoL) : Real(0);
        h[k] = w0[k] * voidage * buoy;  // slip v_k for now
        flux += ck * h[k];
    }
    for (std::size_t k = 0; k < classes; ++k) h[k] = w0[k] > 0 ? (h[k] - flux) / w0[k] : Real(0);
}

}  // namespace nigori

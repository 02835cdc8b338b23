#pragma once
/// Wendland C2 kernel in 2-D (isph.md §2): W = a (1 - q/2)^4 (2q + 1), q = r/h, support 2h,
/// a = 7 / (4 pi h^2).
#include "base.h"

namespace nigori {

class WendlandKernel {
  public:
    WendlandKernel() = default;
    explicit WendlandKernel(Real h_)
        : h(h_),
          alpha(Real(7) / (4 * Pi * h_ * h_)),
          cdW(-5 * alpha / h),
          cdWOverR(-5 * alpha / (h * h)),
          cd2W(alpha / (h * h)),
          cKhl(Real(7.5) * alpha / (h * h)) {}

    Real H() const { return h; }
    Real Support() const { return 2 * h; }  ///< m, r_e = 2h

    /// 1/m^2, W(r).
    Real W(Real r) const {
        const Real q = r / h;
        if (q >= 2) return 0;
        const Real s = 1 - Real(0.5) * q;
        return alpha * s * s * s * s * (2 * q + 1);
    }
    /// 1/m^3, dW/dr = -(5 a / h) q (1 - q/2)^3.
    Real dW(Real r) const {
        const Real q = r / h;
        if (q >= 2) return 0;
        const Real s = 1 - Real(0.5) * q;
        return cdW * q * s * s * s;
    }
    /// 1/m^4, (dW/dr) / r = -(5 a / h^2) (1 - q/2)^3; regular at r = 0.
    Real dWOverR(Real r) const {
        const Real q = r / h;
        if (q >= 2) return 0;
        const Real s = 1 - Real(0.5) * q;
        return cdWOverR * s * s * s;
    }
    /// 1/m^4, d2W/dr2 = (a / h^2) (1 - q/2)^2 (10 q - 5).
    Real d2W(Real r) const {
        const Real q = r / h;
        if (q >= 2) return 0;
        const Real s = 1 - Real(0.5) * q;
        return cd2W * s * s * (10 * q - 5);
    }
    /// 1/m^4, HL weight K_HL = W'' - W'/r = (15 a / (2 h^2)) q (1 - q/2)^2 >= 0 (isph.md §7.3).
    Real Khl(Real r) const {
        const Real q = r / h;
        if (q >= 2) return 0;
        const Real s = 1 - Real(0.5) * q;
        return cKhl * q * s * s;
    }
    /// Gradient with respect to r_i of W(|r_i - r_j|), given rij = r_i - r_j.
    Vec2 Grad(const Vec2& rij, Real r) const { return dWOverR(r) * rij; }

  private:
    Real h = 1;
    Real alpha = 1;
    // The factors of dW, dW/r, d2W and K_HL, formed once as each function's leading product
    // formed them (the same bits; a division less per pair, which the compiler cannot hoist
    // out of a loop that stores Reals).
    Real cdW = -5;
    Real cdWOverR = -5;
    Real cd2W = 1;
    Real cKhl = Real(7.5);
};

}  // namespace nigori

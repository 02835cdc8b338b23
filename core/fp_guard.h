#pragma once
/// Floating-point traps off while alive. Mesa's llvmpipe JIT code and its worker threads (which
/// inherit the creating thread's FP environment) compute with infinities on purpose, so every
/// call into OSMesa runs under this guard, as does the evaluation of a case's formulas (a
/// division by zero there is an answer to check, not a bug); the tests and debug runs keep
/// their traps elsewhere.
#include <cfenv>

namespace nigori {

class FpTrapsOff {
  public:
    FpTrapsOff() { feholdexcept(&saved); }
    ~FpTrapsOff() {
        feclearexcept(FE_ALL_EXCEPT);
        fesetenv(&saved);
    }
    FpTrapsOff(const FpTrapsOff&) = delete;
    FpTrapsOff& operator=(const FpTrapsOff&) = delete;

  private:
    std::fenv_t saved;
};

}  // namespace nigori

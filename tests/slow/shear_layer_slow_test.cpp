// The stratified shear layer (tests/verification/shear_layer_test.cpp) at 5 mm. Measured with
// the defaults (scheme.shifting_velocity = "interfaces_carried"): 0 of 3600 particles across by
// 10 s, the thickness 40.00 -> 39.98 mm. With the Taylor correction of u everywhere (--set
// scheme.shifting_velocity='"taylor"', the default before 2026-12-25) 85-103 (2.4-2.9 %) across,
// +1.45 mm; without shifting the run blows up at t = 4.4 s.
#include <gtest/gtest.h>

#include "tests/support/shear_layer.h"

namespace nigori {
namespace {

TEST(ShearLayerSlow, LayersSlideWithoutMixingAtFiveMillimetres) {
    testing::ExpectLayersSlideWithoutMixing(0.005);
}

}  // namespace
}  // namespace nigori

// The stratified shear layer (tests/verification/shear_layer_test.cpp) at 5 mm. Measured:
// 56 of 3600 particles (1.56 %) across by 10 s, over the 1 % bound; the 10-90 % thickness
// +2.2 mm (nigori run cases/shear_layer.toml --set particles.spacing=0.005).
#include <gtest/gtest.h>

#include "tests/support/shear_layer.h"

namespace nigori {
namespace {

TEST(ShearLayerSlow, LayersSlideWithoutMixingAtFiveMillimetres) {
    testing::ExpectLayersSlideWithoutMixing(0.005);
}

}  // namespace
}  // namespace nigori

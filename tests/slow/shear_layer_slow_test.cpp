// The stratified shear layer (tests/verification/shear_layer_test.cpp) at 5 mm.
#include <gtest/gtest.h>

#include "tests/support/shear_layer.h"

namespace nigori {
namespace {

TEST(ShearLayerSlow, LayersSlideWithoutMixingAtFiveMillimetres) {
    const Real d0 = 0.005;
    const testing::ShearLayerResult r = testing::RunShearLayer(d0);
    EXPECT_LT(r.crossed, 0.01 * r.layerParticles) << "particles carried across, of a layer";
    EXPECT_LT(r.thickness - r.thickness0, d0) << "interface thickness growth, m";
}

}  // namespace
}  // namespace nigori

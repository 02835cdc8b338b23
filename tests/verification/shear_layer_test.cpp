// The stratified shear layer (issue 14; cases/shear_layer.toml): two layers 1 % apart in
// density slide past each other at -+0.035 m/s for 10 s. Every gradient Richardson number is
// above 0.8, so the flow is linearly stable (Miles-Howard): particles carried across the mean
// interface and a thickening interface are the numerics' own mixing. At 1 cm with the
// defaults: 0 of 900 particles across, the thickness 40.00 -> 40.00 mm (2 of 900 and 40.23 mm
// with the Taylor correction of u everywhere, scheme.shifting_velocity = "taylor"); with
// scheme.shifting = false (nigori run cases/shear_layer.toml --set scheme.shifting=false):
// 17 (1.9 %) across. 5 mm: ShearLayerSlow.
#include "tests/support/shear_layer.h"

#include <gtest/gtest.h>

namespace nigori {
namespace {

TEST(ShearLayer, LayersSlideWithoutMixingAtOneCentimetre) {
    testing::ExpectLayersSlideWithoutMixing(0.01);
}

}  // namespace
}  // namespace nigori

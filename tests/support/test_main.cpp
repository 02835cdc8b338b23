// Test runner: floating-point traps on, so a NaN or division by zero fails where it is made.
#include <gtest/gtest.h>

#include <cfenv>

int main(int argc, char** argv) {
    testing::InitGoogleTest(&argc, argv);
    feenableexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
    return RUN_ALL_TESTS();
}

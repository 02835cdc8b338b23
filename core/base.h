#pragma once
/// Basic types of nigori's core: the Real type, 2-D vectors, constants.
#include <Eigen/Core>
#include <Eigen/LU>
#include <cstdint>
#include <vector>

namespace nigori {

#ifdef NIGORI_REAL_FLOAT
using Real = float;
#else
using Real = double;
#endif

using Vec2 = Eigen::Matrix<Real, 2, 1>;
using Mat2 = Eigen::Matrix<Real, 2, 2>;

constexpr Real Pi = Real(3.14159265358979323846);

}  // namespace nigori

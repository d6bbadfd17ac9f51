#pragma once
// Fixed-size Eigen aliases shared by every part of the core.
#include <Eigen/Dense>
#include <cstdint>

namespace mlsrk {

using Index = std::int64_t;

template <int Dim> using Vec = Eigen::Matrix<double, Dim, 1>;
template <int Dim> using Mat = Eigen::Matrix<double, Dim, Dim>;
template <int Dim> using IVec = Eigen::Matrix<std::int64_t, Dim, 1>;
// Linear basis h(r) = [1, r_1, ..., r_d] has Dim + 1 entries.
template <int Dim> using BasisVec = Eigen::Matrix<double, Dim + 1, 1>;
template <int Dim> using MomentMat = Eigen::Matrix<double, Dim + 1, Dim + 1>;
// d b / d x: column k is the derivative of b with respect to x_k.
template <int Dim> using BasisJac = Eigen::Matrix<double, Dim + 1, Dim>;

}  // namespace mlsrk

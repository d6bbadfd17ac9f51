#pragma once
// Signed singular value decomposition F = U diag(σ) Vᵀ with U, V proper rotations
// (det = +1), as plasticity needs it (Irving et al. 2004, "Invertible finite elements"):
// σ_1 ≥ … ≥ σ_{d−1} ≥ |σ_d|, and σ_d < 0 exactly when det F < 0 (an inverted element), so
// that the return mappings see inversion as a negative stretch instead of a reflection
// hidden in U or V. Finite for every finite F, including F = 0, rank-deficient and
// inverted F (no NaN): 2D is closed form with atan2, 3D is Eigen's two-sided Jacobi SVD,
// whose rotations stay orthonormal for degenerate input.
#include <cmath>

#include <Eigen/SVD>

#include "mlsrk/core/types.hpp"

namespace mlsrk {

template <int Dim>
struct Svd {
  Mat<Dim> U, V;
  Vec<Dim> sigma;
};

// 2×2 closed form: F = R(φ) diag(s1, s2) R(θ) with E = (F00+F11)/2, Fm = (F00−F11)/2,
// G = (F10+F01)/2, H = (F10−F01)/2, s1 = √(E²+H²) + √(Fm²+G²) ≥ |s2|,
// s2 = √(E²+H²) − √(Fm²+G²) (sign of det F), φ ± θ = atan2(H, E) ± atan2(G, Fm)... halved.
inline Svd<2> signed_svd(const Mat<2>& F) {
  const double E = 0.5 * (F(0, 0) + F(1, 1)), Fm = 0.5 * (F(0, 0) - F(1, 1));
  const double G = 0.5 * (F(1, 0) + F(0, 1)), H = 0.5 * (F(1, 0) - F(0, 1));
  const double Q = std::hypot(E, H), R = std::hypot(Fm, G);
  const double a1 = std::atan2(G, Fm), a2 = std::atan2(H, E);  // atan2(0, 0) = 0: no NaN
  const double theta = 0.5 * (a2 - a1), phi = 0.5 * (a2 + a1);
  Svd<2> s;
  s.sigma << Q + R, Q - R;
  const double cp = std::cos(phi), sp = std::sin(phi), ct = std::cos(theta), st = std::sin(theta);
  s.U << cp, -sp, sp, cp;
  // V = R(θ)ᵀ = R(−θ)
  s.V << ct, st, -st, ct;
  return s;
}

inline Svd<3> signed_svd(const Mat<3>& F) {
  Eigen::JacobiSVD<Mat<3>> jac(F, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Svd<3> s;
  s.U = jac.matrixU();
  s.V = jac.matrixV();
  s.sigma = jac.singularValues();  // descending, ≥ 0
  // Move reflections into the smallest singular value: U, V become rotations.
  if (s.U.determinant() < 0.0) {
    s.U.col(2) *= -1.0;
    s.sigma[2] *= -1.0;
  }
  if (s.V.determinant() < 0.0) {
    s.V.col(2) *= -1.0;
    s.sigma[2] *= -1.0;
  }
  return s;
}

template <int Dim>
inline Mat<Dim> svd_compose(const Svd<Dim>& s) {
  return s.U * s.sigma.asDiagonal() * s.V.transpose();
}

template <int Dim>
inline Mat<Dim> svd_compose(const Svd<Dim>& s, const Vec<Dim>& sigma) {
  return s.U * sigma.asDiagonal() * s.V.transpose();
}

}  // namespace mlsrk

#pragma once
// Tensor-product cubic B-spline kernel of docs/design.md §1:
//   Φ(r) = Π_k B(r_k),  B(q) = 2/3 − q² + |q|³/2 (|q| < 1), (2 − |q|)³/6 (1 ≤ |q| < 2).
// Support is the open box |r_k| < 2; ∫B = 1, so W(x) = Φ(x/a)/a^d is normalized.
#include <algorithm>
#include <cmath>

#include "mlsrk/core/types.hpp"

namespace mlsrk {

// Kernel support half-width in units of the kernel scale a.
inline constexpr double kKernelSupport = 2.0;

// Branch-free (both pieces evaluated, one selected): the per-pair loops of the correction
// pass then compile to straight-line, vectorizable code. The selected expression is the
// same as the piecewise one, so values are bit-identical; NaN maps to 0 as before.
inline double bspline3(double q) {
  const double s = std::abs(q);
  const double t = std::max(0.0, 2.0 - s);  // 0 outside the support
  const double inner = 2.0 / 3.0 - s * s + 0.5 * s * s * s;
  const double outer = t * t * t / 6.0;
  return s < 1.0 ? inner : outer;
}

inline double bspline3_derivative(double q) {
  const double s = std::abs(q);
  const double sign = q < 0.0 ? -1.0 : 1.0;
  const double t = std::max(0.0, 2.0 - s);
  const double inner = sign * (-2.0 * s + 1.5 * s * s);
  const double outer = -sign * 0.5 * t * t;
  return s < 1.0 ? inner : outer;
}

// Value and gradient (with respect to r) of Φ at r. Returns Φ; writes ∇_r Φ.
template <int Dim>
inline double kernel_value_gradient(const Vec<Dim>& r, Vec<Dim>& grad) {
  double b[Dim], db[Dim];
  for (int k = 0; k < Dim; ++k) {
    b[k] = bspline3(r[k]);
    db[k] = bspline3_derivative(r[k]);
  }
  double phi = 1.0;
  for (int k = 0; k < Dim; ++k) phi *= b[k];
  for (int k = 0; k < Dim; ++k) {
    double g = db[k];
    for (int l = 0; l < Dim; ++l)
      if (l != k) g *= b[l];
    grad[k] = g;
  }
  return phi;
}

template <int Dim>
inline double kernel_value(const Vec<Dim>& r) {
  double phi = 1.0;
  for (int k = 0; k < Dim; ++k) phi *= bspline3(r[k]);
  return phi;
}

}  // namespace mlsrk

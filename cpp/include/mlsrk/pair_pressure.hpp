#pragma once
// The pair pressure: a share θ of a fluid's pressure exerted through central pair forces
// (the symmetric SPH form, Monaghan 1992, ARAA 30),
//   f_i = −Σ_j θ_ij (p_i + p_j) V_i V_j ∇_i W(x_i − x_j) / c,
// instead of through the MLSRK Galerkin force, which carries the other 1 − θ.
//
// Why: under compression the Galerkin force of nodal integration has modes with negative
// stiffness (volume-preserving motions at 3–5 Δx wavelength, whose second-order volume
// change the rate form J̇ = J tr L does not see): a perfect lattice in a periodic box at
// p = 0.02 K grows round-off into a flow that releases the pressure within ~2000 steps,
// at a rate proportional to √p, for any blending or filter. The pair form is the exact
// gradient of a kernel-sum energy, stiff against exactly those modes (it pushes particles
// toward a uniform arrangement), and being central and antisymmetric it keeps Σ m u and
// Σ x × m u. c normalizes it so that it is a consistent pressure gradient on a lattice:
// c = (1/d) Σ_j V_j ∇_i W_ij · (x_j − x_i) on the rest lattice of spacing Δx.
#include <cmath>

#include "mlsrk/types.hpp"

namespace mlsrk {

// Radial cubic B-spline W(q) = B(|r|/a) (support |r| < 2a, inside the neighbor box):
// returns dW/dr (≤ 0) at distance r.
inline double radial_kernel_derivative(double r, double inv_a) {
  const double q = r * inv_a;
  if (q < 1.0) return inv_a * (-2.0 * q + 1.5 * q * q);
  if (q < 2.0) {
    const double t = 2.0 - q;
    return -inv_a * 0.5 * t * t;
  }
  return 0.0;
}

// c for volumes V = Δx^d on the square lattice of spacing Δx with kernel scale a.
template <int Dim>
double pair_pressure_normalization(double spacing, double a) {
  const int reach = static_cast<int>(std::ceil(2.0 * a / spacing));
  double V = 1.0;
  for (int k = 0; k < Dim; ++k) V *= spacing;
  double sum = 0.0;
  int idx[3] = {-reach, -reach, -reach};
  while (true) {
    Vec<Dim> d;
    for (int k = 0; k < Dim; ++k) d[k] = idx[k] * spacing;
    const double r = d.norm();
    // ∇_i W_ij · (x_j − x_i) = −W'(r) r ≥ 0
    if (r > 0.0) sum += -V * radial_kernel_derivative(r, 1.0 / a) * r;
    int k = 0;
    while (k < Dim && ++idx[k] > reach) idx[k++] = -reach;
    if (k == Dim) break;
  }
  return sum / Dim;
}

}  // namespace mlsrk

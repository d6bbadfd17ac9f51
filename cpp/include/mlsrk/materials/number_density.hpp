#pragma once
// Fluid pressure from the number density, through central pair forces (Hu & Adams 2006,
// JCP 213): each fluid particle's volume is a function of the configuration,
//   V_i = C / Σ_j W(|x_i − x_j|)   (C: V = Δx^d on the rest lattice),
// J_i = V_i / V0_i sets its pressure by the equation of state, and the pressure force is
// the exact gradient of the stored energy Σ_i V0_i ψ(J_i) (for its share θ, below),
//   f_i = −Σ_j (p_i V_i² + p_j V_j²) W'(r_ij) e_ij / (κ C),   e_ij = (x_i − x_j)/r_ij,
// while the Galerkin force carries the rest of the stress (viscous, deviatoric).
//
// Why (docs/design.md §5): with J from J̇ = J tr L the discrete volume is not a function
// of the configuration, and under compression volume-preserving motions of 3–5 Δx
// wavelength release the stored energy: a perfect lattice in a periodic box at
// p = 0.02 K grew round-off to 1e-2 c in 3000 steps. Here the energy is a function of the
// positions and the compressed lattice stays at round-off (3e-15 c over 8000 steps);
// the forces are central and antisymmetric, so Σ m u and Σ x × m u are kept exactly.
// The kernel is Wendland C2 (support 2a): with the cubic B-spline the square lattice is
// a saddle of this energy and rearranges (pressure fell 20 %), with Wendland C2 it is a
// minimum (Dehnen & Aly 2012, MNRAS 425: no pairing).
//
// κ: on a lattice, Σ_j W'(r_j) r_j / d differs from −Σ_j W(r_j) (their continuum
// values agree); dividing the force by κ = −Σ_j W'(r_j) r_j / (d Σ_j W(r_j)) makes it a
// consistent pressure gradient, −V ∇p, with the bulk modulus K (a constant factor:
// the force stays the gradient of Σ V0 ψ / κ).
// The share: a fluid particle's J is J_F^{1−θ} J_config^θ (J_F the rate form's,
// J̇ = J tr L, kept in F), θ = kNumberDensityShare of its pressure acts through these pair
// forces and the rest through the Galerkin force. Any θ > 0 adds the configuration's
// stiffness to the modes the rate form misses; the Galerkin force keeps the linear
// consistency the pair forces lack on a distorted arrangement. Measured (docs/design.md
// §5.1): θ = 1 holds a resting column but its pair-force error on the stretched
// arrangement of a Taylor–Green vortex (32², c = 10 U) took L1 to 0.88; θ = 0.2 holds
// the column (5.5e-6 √(gH) after 1e5 steps) and the compressed periodic lattice (1e-15 c
// after 15 000 steps), with Taylor–Green L1 0.0275 (rate form alone 0.0195); θ = 0.1
// let the lattice grow to 1.4e-4 c in 6000 steps, and a resting column moved 0.15 Δx in
// 20 000 steps.
// F's J_F is drawn toward the blend by a share r of their ratio per step,
// J_F ← J_F (J/J_F)^r: with r = 0 the two drift apart in splashes (the 2D dam break had
// 23 % of its fluid in lone particles at 2 s, the rate form alone 10 %), with r = 1 (F
// keeps the blend) the configuration's arrangement error takes over in the vortex (L1
// 0.26). r = 0.01: Taylor–Green L1 0.0294, lone particles 13 % at 1 s and 9 % at 2 s.
//
// The reference: J_i = ref_i C / (V0_i Σ_j W_ij). ref_i is set at the first step to the
// state's J over the configuration's, so a jittered set, an initial pressure field
// (Taylor–Green) or the hydrostatic start begin in balance (a 0.45 Δx jitter started
// still water at 7.6 √(gH) without it). Where the neighborhood is one-sided (its
// one-sidedness weight w < 1, solver.cpp volume_pass) it follows the state, ref ← ref^w (J/J_raw)^{1−w},
// so a particle that packs closely at a free surface (a dam-break toe pairs at 0.5 Δx)
// joins the bulk in balance instead of being shot out (the 20-cell dam-break front
// error against the peers' consensus: 0.083 without, 0.026 with). Where w = 1 it is kept:
// there the energy is a function of the positions and the force its exact gradient.
// A particle of another material next to a fluid one bounds it like a wall: the pair
// uses the fluid particle's pressure for both.
#include <cmath>

#include "mlsrk/core/types.hpp"

namespace mlsrk {

// θ of the header comment.
inline constexpr double kNumberDensityShare = 0.2;
// θ with time_integration = "implicit" (implicit_step.hpp): the whole pressure on the pair
// forces wherever the neighborhood is full. There the pressure is a function of the
// positions, so backward Euler on its energy only dissipates: a resting 2D column
// (H/Δx = 20, Δt = 0.01 s, 14 explicit limits) stayed at 4e-7 √(gH) over 8 s with θ = 1,
// 6e-5 with θ = 0.2 (and grew from t = 2 s before the pair forces' radial stiffness joined
// the operator); the 2D dam break's consensus front error at 20 cells, cfl 0.4: 0.017
// with θ = 1, 0.037 with 0.2 (10 cells: 0.118 against 0.092).
inline constexpr double kImplicitNumberDensityShare = 1.0;
// r of the header comment (per step).
inline constexpr double kRateFormRelaxation = 0.01;
// The relaxation acts only on the part of ln(J/J_F) beyond ±kRateFormDeadBand. In steady
// shear the configuration's volume fluctuates as rows slide past each other (by less
// than 1e-3); relaxed toward it, J_F followed the fluctuation (even at r = 0.001) and
// the pressure pumped the rows: plane Couette flow at c = 30 m/s (benchmarks/couette.py)
// was 1.03 % of U off at 48 h²/ν, 0.245 % with the band (or with r = 0; band 1e-4:
// 0.87 %). The splashes' drift is larger and is still relaxed: lone fluid particles at
// 1 / 2 s, dam_break_2d 7.12 / 3.00 → 7.38 / 2.75 %, default scene 4.10 / 1.20 → 3.10 /
// 1.50 % (with r = 0: 6.62 / 3.00 and 4.80 / 3.40 %); Taylor–Green 32² L1 0.0278 →
// 0.0254; dam-break front errors 0.0577 / 0.0258 / 0.0566 → 0.0569 / 0.0266 / 0.0572.
inline constexpr double kRateFormDeadBand = 1e-3;
// J_config is kept within [b, 1/b] of the rate form's J: without the bound the water of
// the galton_board scene, splashing onto its pegs at 3 m/s, ran away at t = 0.57 s (a
// particle pressed onto its own mirror image sees a near-zero volume and a pressure of
// order K). The resting-column and lattice deviations are 1e-3 and smaller. b = 0.97
// made the dam break's spray worse (15.75 / 14.37 % lone particles at 1 / 2 s, against
// 14.25 / 9.88 % with 0.9).
inline constexpr double kConfigurationBound = 0.9;

// Wendland C2 W(q) = (1 − q/2)⁴ (1 + 2q), q = r/a < 2 (unnormalized: C absorbs it).
inline double radial_kernel(double r, double inv_a) {
  const double q = r * inv_a;
  if (q >= 2.0) return 0.0;
  const double t = 1.0 - 0.5 * q;
  return t * t * t * t * (1.0 + 2.0 * q);
}

// dW/dr (≤ 0) at distance r.
inline double radial_kernel_derivative(double r, double inv_a) {
  const double q = r * inv_a;
  if (q >= 2.0) return 0.0;
  const double t = 1.0 - 0.5 * q;
  return inv_a * (-5.0 * q * t * t * t);
}

// W'(r)/r, finite at r = 0 (W'(q)/q = −5 t³ / a with t = 1 − q/2): no division per pair.
inline double radial_kernel_derivative_over_r(double r, double inv_a) {
  const double q = r * inv_a;
  if (q >= 2.0) return 0.0;
  const double t = 1.0 - 0.5 * q;
  return -5.0 * inv_a * inv_a * t * t * t;
}

// Sums over the square lattice of spacing Δx (self included) of W(r) and of −W'(r) r / d.
template <int Dim>
void lattice_kernel_sums(double spacing, double a, double& sum, double& gradient_sum) {
  const int reach = static_cast<int>(std::ceil(2.0 * a / spacing));
  sum = gradient_sum = 0.0;
  int idx[3] = {-reach, -reach, -reach};
  while (true) {
    Vec<Dim> d;
    for (int k = 0; k < Dim; ++k) d[k] = idx[k] * spacing;
    const double r = d.norm();
    sum += radial_kernel(r, 1.0 / a);
    gradient_sum += -radial_kernel_derivative(r, 1.0 / a) * r / Dim;
    int k = 0;
    while (k < Dim && ++idx[k] > reach) idx[k++] = -reach;
    if (k == Dim) break;
  }
}

// C and κ of the header comment.
template <int Dim>
void number_density_constants(double spacing, double a, double& C, double& kappa) {
  double sum, gradient_sum;
  lattice_kernel_sums<Dim>(spacing, a, sum, gradient_sum);
  double cell = 1.0;
  for (int k = 0; k < Dim; ++k) cell *= spacing;
  C = cell * sum;
  kappa = gradient_sum / sum;
}

}  // namespace mlsrk

#pragma once
// Grain contact between the particles of a granular material (Sand; docs/design.md §7).
// The continuum's stress alone lets two sand particles close up: the Drucker–Prager
// return keeps no tension and nodal integration has no stiffness against a pair's
// relative motion the kernel does not resolve, so a collapsing column paired up (a
// fifth of its particles within Δx/2 of another, deposit area 0.9 of the column's) and
// its deposit never came to rest. Two pair terms, both central and antisymmetric, so
// that Σ m u and Σ x × m u are kept to round-off:
//   spring  f_i = k (r0 − r) e for r = |x_i − x_j| < r0 = 0.8 Δx, e = (x_i − x_j)/r,
//           k = κ (λ + 2μ) Δx^{d−2}: the stiffness of a lattice bond of the material
//           (a strain (r0 − r)/Δx at the P-wave modulus over the face Δx^{d−1}), so the
//           pair frequency √(k/m*) = √(2κ) c/Δx stays inside the explicit step's
//           bound (ω Δt = 0.57 √κ at cfl 0.4);
//   dashpot a Jacobi relaxation of the normal relative velocity of the touching pairs:
//           u_i += Σ_j β_ij (m*/m_i) ((u_j − u_i)·e) e, β_ij = (1 − e^{−2ζωΔt}) ·
//           2/(n_i + n_j), n_i the contacts of i, ζ = 0.7 of critical. The shares of a
//           row sum to below one, so it only removes energy whatever the step (an
//           explicit dashpot 2ζ√(k m*) in the force was unstable at ζ ≥ 1 or at a wider
//           reach). It runs on the velocities after the pair filter (Solver::grain_pass).
// With the contact on, grains move with u, not u + δ (Solver::advection_pass): the drift
// does work no stress sees, and it was what kept the deposit jittering. And a grain with
// no other particle within 1.3 Δx is out of contact and carries no stress: after the
// return map its F_e = R S becomes R (Solver::plasticity_pass). Without that, grains left
// alone at the lifted gates of benchmarks/sand_repose.py --cases poured kept the
// compression their sparse neighbourhood's L had given them (det F_e 0.3, |σ| 1e6 Pa),
// their wall images threw them off at up to 5.5 m/s (KE 16 J at 7 s) and the heap never
// settled; with it (and Solver::touches) the heaps come to rest (KE ≤ 3e-18 J at
// φ = 20–40°, dx = 0.01).
#include <cmath>

#include "mlsrk/core/types.hpp"
#include "mlsrk/materials/material_params.hpp"

namespace mlsrk {

struct GrainContact {
  static constexpr double reach = 0.8;          // r0 / Δx: touching pairs
  static constexpr double damping_ratio = 0.7;  // ζ of the dashpot
  static constexpr double loose = 1.3;          // Δx: no neighbour this close: no stress

  // Pair stiffness of a material (0: not granular, a mixture, or the contact off: κ = 0).
  // Mixtures of kind Sand (wet sand, starch: mixture.hpp) keep the continuum alone: a
  // slurry's phases change its stiffness and yield, and contacts were not measured there.
  template <int Dim>
  static double stiffness(const MaterialParams& m, double kappa, double spacing) {
    if (!m.granular() || m.phases > 0 || !(kappa > 0.0)) return 0.0;
    return kappa * (m.lambda + 2.0 * m.mu) * std::pow(spacing, Dim - 2);
  }

  // Spring force on i from j, d = x_i − x_j; zero beyond r0.
  template <int Dim>
  static Vec<Dim> spring(const Vec<Dim>& d, double k, double r0) {
    const double r = d.norm();
    if (!(r < r0) || !(r > 0.0)) return Vec<Dim>::Zero();
    return (k * (r0 - r) / r) * d;
  }

  // Share of the pair's normal relative velocity the dashpot removes in a step of dt,
  // before the 2/(n_i + n_j) split: 1 − e^{−2ζωΔt}, ω = √(k/m*).
  static double dashpot_share(double k, double reduced_mass, double dt) {
    return 1.0 - std::exp(-2.0 * damping_ratio * std::sqrt(k / reduced_mass) * dt);
  }
};

}  // namespace mlsrk

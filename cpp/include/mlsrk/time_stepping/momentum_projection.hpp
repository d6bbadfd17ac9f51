#pragma once
// Makes a velocity increment momentum-free: given increments du_i of the free particles,
// subtracts, per connected component C of the neighbor graph (connected_components.hpp),
// the rigid motion c_C + ω_C × (x_i − x̄_C) (x̄_C the component's center of mass) that
// carries its net momentum Σ_C m du and net angular momentum Σ_C m (x − x̄_C) × du, so that
// afterwards both are zero to round-off in every component, hence in total. This is the
// least-squares (mass-weighted) projection of du onto the momentum-conserving increments,
// used by the velocity blending u ← u + (1 − α_b)(u^h − u), whose raw increments carry
// momentum because Σ_i m_i u^h_i ≠ Σ_i m_i u_i. Per component, because bodies that do not
// touch exchange nothing: a global projection let a particle alone far away move a
// resting block by 4e-8 Δx.
//
// Sums run serially in storage order: the result does not depend on the thread count.
// On periodic axes angular momentum is not defined; with any periodic axis only the
// linear part is removed. Particles with label −1 (kinematic) are left alone.
//
// In a domain-decomposed run (partition.hpp) the labels are global, the sums run over the
// owned rows and are summed over the pieces before they are used, and every row (halo
// too) is corrected.
#include <cstdint>
#include <vector>

#include "mlsrk/core/parallel.hpp"
#include "mlsrk/core/types.hpp"
#include "mlsrk/time_stepping/partition.hpp"

namespace mlsrk {

template <int Dim>
void remove_net_momentum(const std::vector<Vec<Dim>>& x, const std::vector<double>& m,
                         const std::vector<Index>& label, Index components, bool angular,
                         std::vector<Vec<Dim>>& du, const Partition& part = Partition{}) {
  const size_t n = x.size(), k = static_cast<size_t>(components);
  const size_t own = static_cast<size_t>(part.rows(static_cast<Index>(n)));
  std::vector<double> mass(k, 0.0);
  std::vector<Vec<Dim>> mx(k, Vec<Dim>::Zero()), p(k, Vec<Dim>::Zero());
  for (size_t i = 0; i < own; ++i) {
    const Index c = label[i];
    if (c < 0) continue;
    mass[c] += m[i];
    mx[c] += m[i] * x[i];
    p[c] += m[i] * du[i];
  }
  sum_over_pieces(part, mass, mx, p);
  for (size_t c = 0; c < k; ++c) {
    p[c] /= mass[c];   // velocity c_C
    mx[c] /= mass[c];  // center x̄_C
  }
  if (!angular) {
#pragma omp parallel for schedule(static) if (parallel_items(static_cast<Index>(n)))
    for (size_t i = 0; i < n; ++i)
      if (label[i] >= 0) du[i] -= p[label[i]];
    return;
  }
  if constexpr (Dim == 2) {
    std::vector<double> torque(k, 0.0), inertia(k, 0.0);
    for (size_t i = 0; i < own; ++i) {
      const Index c = label[i];
      if (c < 0) continue;
      const Vec<2> r = x[i] - mx[c];
      torque[c] += m[i] * (r[0] * du[i][1] - r[1] * du[i][0]);
      inertia[c] += m[i] * r.squaredNorm();
    }
    sum_over_pieces(part, torque, inertia);
    for (size_t c = 0; c < k; ++c) torque[c] = inertia[c] > 0.0 ? torque[c] / inertia[c] : 0.0;
#pragma omp parallel for schedule(static) if (parallel_items(static_cast<Index>(n)))
    for (size_t i = 0; i < n; ++i) {
      const Index c = label[i];
      if (c < 0) continue;
      const Vec<2> r = x[i] - mx[c];
      du[i] -= p[c] + torque[c] * Vec<2>(-r[1], r[0]);
    }
  } else {
    std::vector<Vec<3>> torque(k, Vec<3>::Zero());
    std::vector<Mat<3>> inertia(k, Mat<3>::Zero());
    for (size_t i = 0; i < own; ++i) {
      const Index c = label[i];
      if (c < 0) continue;
      const Vec<3> r = x[i] - mx[c];
      torque[c] += m[i] * r.cross(du[i]);
      inertia[c] += m[i] * (r.squaredNorm() * Mat<3>::Identity() - r * r.transpose());
    }
    sum_over_pieces(part, torque, inertia);
    // A component on a line (or a single particle) has a singular inertia: solve in the
    // least-squares sense.
#pragma omp parallel for schedule(static) if (parallel_rows(static_cast<Index>(k)))
    for (size_t c = 0; c < k; ++c) torque[c] = inertia[c].completeOrthogonalDecomposition().solve(torque[c]);
#pragma omp parallel for schedule(static) if (parallel_items(static_cast<Index>(n)))
    for (size_t i = 0; i < n; ++i) {
      const Index c = label[i];
      if (c < 0) continue;
      du[i] -= p[c] + torque[c].cross(Vec<3>(x[i] - mx[c]));
    }
  }
}

// Makes a drift of the positions torque-free: particles that move with u_i + δ_i instead
// of u_i change Σ x × m u at the rate Σ m δ × u. Subtracting b_C × u_i from every δ_i of
// component C (in 2D λ_C R u_i, R the quarter turn), with b_C the least-squares solution of
// Σ_C m (b × u_i) × u_i = −K b = −Σ_C m δ_i × u_i, K = Σ_C m (|u|² I − u uᵀ), makes that
// rate zero per component. The drift does not touch the velocities, so Σ m u is not
// affected. Serial sums in storage order (the same bits for any thread count); the
// per-particle updates and the per-component solves run in parallel.
template <int Dim>
void remove_drift_torque(const std::vector<Vec<Dim>>& u, const std::vector<double>& m,
                         const std::vector<Index>& label, Index components,
                         std::vector<Vec<Dim>>& drift, const Partition& part = Partition{}) {
  const size_t n = u.size(), k = static_cast<size_t>(components);
  const size_t own = static_cast<size_t>(part.rows(static_cast<Index>(n)));
  if constexpr (Dim == 2) {
    std::vector<double> torque(k, 0.0), K(k, 0.0);
    for (size_t i = 0; i < own; ++i) {
      const Index c = label[i];
      if (c < 0) continue;
      torque[c] += m[i] * (drift[i][0] * u[i][1] - drift[i][1] * u[i][0]);
      K[c] += m[i] * u[i].squaredNorm();
    }
    sum_over_pieces(part, torque, K);
    // (λ R u) × u = −λ |u|², R u = (−u_y, u_x)
    for (size_t c = 0; c < k; ++c) torque[c] = K[c] > 0.0 ? -torque[c] / K[c] : 0.0;
#pragma omp parallel for schedule(static) if (parallel_items(static_cast<Index>(n)))
    for (size_t i = 0; i < n; ++i) {
      const Index c = label[i];
      if (c >= 0) drift[i] -= torque[c] * Vec<2>(-u[i][1], u[i][0]);
    }
  } else {
    std::vector<Vec<3>> torque(k, Vec<3>::Zero());
    std::vector<Mat<3>> K(k, Mat<3>::Zero());
    for (size_t i = 0; i < own; ++i) {
      const Index c = label[i];
      if (c < 0) continue;
      torque[c] += m[i] * drift[i].cross(u[i]);
      K[c] += m[i] * (u[i].squaredNorm() * Mat<3>::Identity() - u[i] * u[i].transpose());
    }
    sum_over_pieces(part, torque, K);
    // Σ m (δ − b × u) × u = T − Σ m (b × u) × u = T + K b = 0
#pragma omp parallel for schedule(static) if (parallel_rows(static_cast<Index>(k)))
    for (size_t c = 0; c < k; ++c) torque[c] = K[c].completeOrthogonalDecomposition().solve(Vec<3>(-torque[c]));
#pragma omp parallel for schedule(static) if (parallel_items(static_cast<Index>(n)))
    for (size_t i = 0; i < n; ++i) {
      const Index c = label[i];
      if (c >= 0) drift[i] -= torque[c].cross(u[i]);
    }
  }
}

}  // namespace mlsrk

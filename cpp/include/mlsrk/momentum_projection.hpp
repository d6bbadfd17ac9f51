#pragma once
// Makes a velocity increment momentum-free: given increments du_i of the free particles,
// subtracts the rigid motion c + ω × (x_i − x̄) (x̄ the free particles' center of mass)
// that carries their net momentum Σ m du and their net angular momentum
// Σ m (x − x̄) × du, so that afterwards both are zero to round-off. This is the least-
// squares (mass-weighted) projection of du onto the momentum-conserving increments, used
// by the velocity blending u ← u + (1 − α_b)(u^h − u), whose raw increments carry
// momentum because Σ_i m_i u^h_i ≠ Σ_i m_i u_i.
//
// Sums run serially in storage order: the result does not depend on the thread count.
// On periodic axes angular momentum is not defined; with any periodic axis only the
// linear part is removed.
#include <cstdint>
#include <vector>

#include "mlsrk/types.hpp"

namespace mlsrk {

template <int Dim>
void remove_net_momentum(const std::vector<Vec<Dim>>& x, const std::vector<double>& m,
                         const std::vector<std::uint8_t>& kinematic, bool angular,
                         std::vector<Vec<Dim>>& du) {
  const size_t n = x.size();
  double mass = 0.0;
  Vec<Dim> mx = Vec<Dim>::Zero(), p = Vec<Dim>::Zero();
  for (size_t i = 0; i < n; ++i) {
    if (kinematic[i]) continue;
    mass += m[i];
    mx += m[i] * x[i];
    p += m[i] * du[i];
  }
  if (!(mass > 0.0)) return;
  const Vec<Dim> c = p / mass, xc = mx / mass;
  if (!angular) {
    for (size_t i = 0; i < n; ++i)
      if (!kinematic[i]) du[i] -= c;
    return;
  }
  if constexpr (Dim == 2) {
    double torque = 0.0, inertia = 0.0;
    for (size_t i = 0; i < n; ++i) {
      if (kinematic[i]) continue;
      const Vec<2> r = x[i] - xc;
      torque += m[i] * (r[0] * du[i][1] - r[1] * du[i][0]);
      inertia += m[i] * r.squaredNorm();
    }
    const double w = inertia > 0.0 ? torque / inertia : 0.0;
    for (size_t i = 0; i < n; ++i) {
      if (kinematic[i]) continue;
      const Vec<2> r = x[i] - xc;
      du[i] -= c + w * Vec<2>(-r[1], r[0]);
    }
  } else {
    Vec<3> torque = Vec<3>::Zero();
    Mat<3> inertia = Mat<3>::Zero();
    for (size_t i = 0; i < n; ++i) {
      if (kinematic[i]) continue;
      const Vec<3> r = x[i] - xc;
      torque += m[i] * r.cross(du[i]);
      inertia += m[i] * (r.squaredNorm() * Mat<3>::Identity() - r * r.transpose());
    }
    // A body on a line has a singular inertia: solve in the least-squares sense.
    const Vec<3> w = inertia.completeOrthogonalDecomposition().solve(torque);
    for (size_t i = 0; i < n; ++i) {
      if (kinematic[i]) continue;
      const Vec<3> r = x[i] - xc;
      du[i] -= c + w.cross(r);
    }
  }
}

}  // namespace mlsrk

namespace mlsrk {

// Makes a drift of the positions torque-free: particles that move with u_i + δ_i instead
// of u_i change Σ x × m u at the rate Σ m δ × u. Subtracting b × u_i from every δ_i (in 2D
// λ R u_i, R the quarter turn), with b the least-squares solution of
// Σ m (b × u_i) × u_i = −K b = −Σ m δ_i × u_i, K = Σ m (|u|² I − u uᵀ), makes that rate
// zero. The drift does not touch the velocities, so Σ m u is not affected. Serial sums in
// storage order.
template <int Dim>
void remove_drift_torque(const std::vector<Vec<Dim>>& u, const std::vector<double>& m,
                         const std::vector<std::uint8_t>& kinematic, std::vector<Vec<Dim>>& drift) {
  const size_t n = u.size();
  if constexpr (Dim == 2) {
    double torque = 0.0, k = 0.0;
    for (size_t i = 0; i < n; ++i) {
      if (kinematic[i]) continue;
      torque += m[i] * (drift[i][0] * u[i][1] - drift[i][1] * u[i][0]);
      k += m[i] * u[i].squaredNorm();
    }
    if (!(k > 0.0)) return;
    // (λ R u) × u = −λ |u|², R u = (−u_y, u_x)
    const double lambda = -torque / k;
    for (size_t i = 0; i < n; ++i)
      if (!kinematic[i]) drift[i] -= lambda * Vec<2>(-u[i][1], u[i][0]);
  } else {
    Vec<3> torque = Vec<3>::Zero();
    Mat<3> K = Mat<3>::Zero();
    for (size_t i = 0; i < n; ++i) {
      if (kinematic[i]) continue;
      torque += m[i] * drift[i].cross(u[i]);
      K += m[i] * (u[i].squaredNorm() * Mat<3>::Identity() - u[i] * u[i].transpose());
    }
    // Σ m (δ − b × u) × u = T − Σ m (b × u) × u = T + K b = 0
    const Vec<3> b = K.completeOrthogonalDecomposition().solve(-torque);
    for (size_t i = 0; i < n; ++i)
      if (!kinematic[i]) drift[i] -= b.cross(u[i]);
  }
}

}  // namespace mlsrk

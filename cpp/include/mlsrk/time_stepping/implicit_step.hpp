#pragma once
// The implicit step (time_integration = "implicit", docs/design.md §11): the stiff parts
// of the stress — fluid pressure, viscosity, elastic stress — are integrated by a
// linearly implicit θ-step (θ = kImplicitTheta, below), so that Δt is bound by the velocity CFL and not
// by the sound speed, Δx²ρ/μ or the elastic wave speed.
//
// After the explicit momentum update u* = u + Δt (f(σ^n)/m + g) (σ^n without its viscous
// part), the velocity u^{n+1} = u* + δ solves
//   M u^{n+1} − Δt F(u^{n+1}) = M u*,                                          (1)
// F(u) the internal force of the stress increment a step with velocity u produces: the
// Galerkin force of τ_j = V_j [Δt C_j + C_v,j] : L_j(u) (C the elastic tangent, C_v the
// viscosity, L_j(u) = Σ_k u_k ⊗ ∇N_k(x_j)), and for number-density fluids the pair force
// of the pressure increment from the change of Σ_j W_ij, both scaled by θ. With θ = 1 this
// is one Newton step of backward Euler with an isotropic tangent (Lamé λ_t, μ_t), the semi-implicit scheme of
// Stomakhin et al. 2013 (snow, MPM) on the MLSRK operators: the stress itself is still
// computed from F by the material model (return mapping included) after the step, so the
// tangent only decides how stiffly the velocity responds.
//
// The operator of (1) is M + Δt Dᵀ V C D (+ the Gauss–Newton Hessian of the number-density
// energy, Σ_k β_k ∇S_k ∇S_kᵀ): symmetric positive definite because the force gathers read
// the transposed pair-table entries of the velocity gradient (pair_table.hpp), so it is
// solved by conjugate gradients with a Jacobi preconditioner, matrix-free. Its condition
// number grows as (c Δt/Δx)², the square of how far past the explicit limit Δt reaches.
// Σ m u changes only by the residual (internal forces sum to zero), so momentum is kept
// to the solver tolerance. Dot products are summed in fixed blocks, so results are
// bit-identical for any thread count.
//
// In a piece of a distributed run (partition.hpp) the solvers' dot products and row
// maxima run over the owned rows and are reduced over the pieces, so every piece takes
// the same iterations; the operator (Solver::implicit_pass) refreshes the halo rows of the
// vector it is applied to from their owners. The halo rows of the iterates are then not
// meaningful: the caller refreshes the solution.
#include <algorithm>
#include <cmath>
#include <vector>

#include "mlsrk/core/types.hpp"
#include "mlsrk/time_stepping/partition.hpp"

namespace mlsrk {

// How much an implicit step may grow over the last one's bound (Solver::stable_dt): the
// steps start at the explicit limit and reach the velocity CFL's within a few dozen steps.
inline constexpr double kImplicitStepGrowth = 1.1;

// The θ of the stiff force: the momentum update applies (1 − θ) f(σ^n) + θ f(σ^{n+1}),
// so the operator of (1) carries θ Δt C (θ = 1 is backward Euler). Chosen by the 2D/3D
// dam break and the plate (benchmarks/implicit_steps.py, docs/design.md §11.4): θ = 1
// let the 3D front lag (consensus error 0.239 at 8 cells, explicit 0.097) and damped the
// plate to 0.79 of its energy in 2.4 periods; θ = 0.6: 0.114 and 0.855; θ = 0.5 kept no
// damping margin for the acoustic modes (0.119, 0.875).
inline constexpr double kImplicitTheta = 0.6;

// What the last solve and all solves so far took.
struct ImplicitStats {
  Index iterations = 0;          // CG iterations of the last step
  double residual = 0.0;         // its relative residual ‖r‖/‖b‖
  Index total_iterations = 0;    // over every implicit step
  Index solves = 0;
  double max_residual = 0.0;     // the largest final relative residual of any step
};

// Σ_i f(i) over [0, n) in blocks of fixed size, the blocks summed in order: the same bits
// for any thread count.
template <class F>
double blocked_sum(Index n, F f, bool parallel) {
  constexpr Index kBlock = 2048;
  const Index blocks = (n + kBlock - 1) / kBlock;
  std::vector<double> part(static_cast<size_t>(blocks), 0.0);
#pragma omp parallel for schedule(static) if (parallel)
  for (Index b = 0; b < blocks; ++b) {
    double s = 0.0;
    const Index end = std::min(n, (b + 1) * kBlock);
    for (Index i = b * kBlock; i < end; ++i) s += f(i);
    part[b] = s;
  }
  double total = 0.0;
  for (double s : part) total += s;
  return total;
}

// Sums (or maxima) over the pieces of a distributed run of the given partial values, in
// one reduction; unchanged in one process.
template <class... Ds>
void reduce_over_pieces(const Partition& part, bool maximum, Ds&... values) {
  if (!part.active()) return;
  std::vector<double> buf{values...};
  maximum ? part.global_max(buf) : part.global_sum(buf);
  size_t at = 0;
  ((values = buf[at++]), ...);
}

// Preconditioned conjugate gradients for A x = b (A symmetric positive definite), x the
// initial guess on entry. apply(x, y) sets y = A x; inv_diag is the Jacobi preconditioner.
// Rows with inv_diag = 0 are held fixed. Stops at ‖r‖ ≤ tol ‖b‖ once every row also has
// |r_i| d_i⁻¹ ≤ tol max_j |b_j| d_j⁻¹ (d⁻¹ = inv_diag): each row's velocity error within tol
// of the largest velocity change. ‖r‖ alone is global: a lone splash particle's row stayed
// unconverged inside a small ‖r‖ and the default scene ran away (docs/design.md §11).
// Returns the iterations taken; `residual` receives ‖r‖/‖b‖ (0 when b = 0).
template <int Dim, class Apply>
Index conjugate_gradient(Apply apply, const std::vector<double>& inv_diag, const std::vector<Vec<Dim>>& b,
                         std::vector<Vec<Dim>>& x, double tol, Index max_iterations, bool parallel,
                         double& residual, const Partition& part = Partition{}) {
  const Index n = static_cast<Index>(b.size()), own = part.rows(n);
  std::vector<Vec<Dim>> r(b.size()), z(b.size()), p(b.size()), q(b.size());
  double bb = blocked_sum(own, [&](Index i) { return inv_diag[i] > 0.0 ? b[i].squaredNorm() : 0.0; }, parallel);
  reduce_over_pieces(part, false, bb);
  residual = 0.0;
  if (!(bb > 0.0)) return 0;
  apply(x, q);
#pragma omp parallel for schedule(static) if (parallel)
  for (Index i = 0; i < n; ++i) {
    r[i] = inv_diag[i] > 0.0 ? Vec<Dim>(b[i] - q[i]) : Vec<Dim>::Zero();
    z[i] = inv_diag[i] * r[i];
    p[i] = z[i];
  }
  double rz = blocked_sum(own, [&](Index i) { return r[i].dot(z[i]); }, parallel);
  double rr = blocked_sum(own, [&](Index i) { return r[i].squaredNorm(); }, parallel);
  reduce_over_pieces(part, false, rz, rr);
  const double goal = tol * tol * bb;
  auto row_max = [&](const std::vector<Vec<Dim>>& v) {
    double m = 0.0;
#pragma omp parallel for schedule(static) reduction(max : m) if (parallel)
    for (Index i = 0; i < own; ++i) m = std::max(m, inv_diag[i] * v[i].norm());
    return m;
  };
  double row_goal = row_max(b), row = row_max(r);
  reduce_over_pieces(part, true, row_goal, row);
  row_goal *= tol;
  Index k = 0;
  while ((rr > goal || row > row_goal) && k < max_iterations) {
    apply(p, q);
    double pq = blocked_sum(own, [&](Index i) { return inv_diag[i] > 0.0 ? p[i].dot(q[i]) : 0.0; }, parallel);
    reduce_over_pieces(part, false, pq);
    if (!(pq > 0.0)) break;  // not positive definite along p (or NaN): reported by residual
    const double alpha = rz / pq;
    row = 0.0;  // row_max(r), taken in the update's own sweep (rows held fixed have r = 0)
#pragma omp parallel for schedule(static) reduction(max : row) if (parallel)
    for (Index i = 0; i < n; ++i) {
      if (!(inv_diag[i] > 0.0)) continue;
      x[i] += alpha * p[i];
      r[i] -= alpha * q[i];
      z[i] = inv_diag[i] * r[i];
      if (i < own) row = std::max(row, inv_diag[i] * r[i].norm());
    }
    double rz_new = blocked_sum(own, [&](Index i) { return r[i].dot(z[i]); }, parallel);
    rr = blocked_sum(own, [&](Index i) { return r[i].squaredNorm(); }, parallel);
    reduce_over_pieces(part, false, rz_new, rr);
    reduce_over_pieces(part, true, row);
    const double beta = rz_new / rz;
    rz = rz_new;
#pragma omp parallel for schedule(static) if (parallel)
    for (Index i = 0; i < n; ++i) p[i] = z[i] + beta * p[i];
    ++k;
  }
  residual = std::sqrt(rr / bb);
  return k;
}

// Jacobi-preconditioned BiCGSTAB (van der Vorst 1992) for the same system, for when the
// operator is not symmetric enough for CG: wall images that reverse the velocity (sticky
// walls, σ mirrored unchanged) and a yielded granular layer made CG stall at a relative
// residual of 1e-3. Same conventions as conjugate_gradient; x holds the initial guess.
template <int Dim, class Apply>
Index bicgstab(Apply apply, const std::vector<double>& inv_diag, const std::vector<Vec<Dim>>& b,
               std::vector<Vec<Dim>>& x, double tol, Index max_iterations, bool parallel, double& residual,
               const Partition& part = Partition{}) {
  const Index n = static_cast<Index>(b.size()), own = part.rows(n);
  using V = std::vector<Vec<Dim>>;
  V r(b.size()), r0(b.size()), p(b.size(), Vec<Dim>::Zero()), v(b.size(), Vec<Dim>::Zero()),
      y(b.size()), s(b.size()), z(b.size()), t(b.size());
  // over the owned rows (local_dot), then over the pieces
  auto local_dot = [&](const V& a, const V& c) {
    return blocked_sum(own, [&](Index i) { return inv_diag[i] > 0.0 ? a[i].dot(c[i]) : 0.0; }, parallel);
  };
  auto dot = [&](const V& a, const V& c) {
    double d = local_dot(a, c);
    reduce_over_pieces(part, false, d);
    return d;
  };
  const double bb = dot(b, b);
  residual = 0.0;
  if (!(bb > 0.0)) return 0;
  apply(x, t);
  for (Index i = 0; i < n; ++i) r[i] = r0[i] = inv_diag[i] > 0.0 ? Vec<Dim>(b[i] - t[i]) : Vec<Dim>::Zero();
  double rho = 1.0, alpha = 1.0, omega = 1.0, rr = dot(r, r);
  const double goal = tol * tol * bb;
  Index k = 0;
  while (rr > goal && k < max_iterations) {
    const double rho_new = dot(r0, r);
    if (!(std::abs(rho_new) > 0.0)) break;
    const double beta = (rho_new / rho) * (alpha / omega);
    rho = rho_new;
    for (Index i = 0; i < n; ++i) {
      p[i] = r[i] + beta * (p[i] - omega * v[i]);
      y[i] = inv_diag[i] * p[i];
    }
    apply(y, v);
    const double r0v = dot(r0, v);
    if (!(std::abs(r0v) > 0.0)) break;
    alpha = rho / r0v;
    for (Index i = 0; i < n; ++i) {
      s[i] = inv_diag[i] > 0.0 ? Vec<Dim>(r[i] - alpha * v[i]) : Vec<Dim>::Zero();
      z[i] = inv_diag[i] * s[i];
    }
    apply(z, t);
    double tt = local_dot(t, t), ts = local_dot(t, s);
    reduce_over_pieces(part, false, tt, ts);
    omega = tt > 0.0 ? ts / tt : 0.0;
    for (Index i = 0; i < n; ++i) {
      if (!(inv_diag[i] > 0.0)) continue;
      x[i] += alpha * y[i] + omega * z[i];
      r[i] = s[i] - omega * t[i];
    }
    rr = dot(r, r);
    ++k;
    if (!(omega != 0.0)) break;
  }
  residual = std::sqrt(rr / bb);
  return k;
}

}  // namespace mlsrk

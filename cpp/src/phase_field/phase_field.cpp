#include "mlsrk/core/parallel.hpp"
#include "mlsrk/phase_field/phase_field.hpp"

#include <algorithm>
#include <cmath>

namespace mlsrk {

namespace {
// Σ_j over the particles j of a term of basis function l evaluated at x_j, for every basis
// function l of a particle, ghosts' rows folded into their source: out[l] =
// Σ_j term(j, N_l(x_j), ∇N_l(x_j)). Rows [0, rows) gather in parallel; far ghosts (no
// rows, only around strongly curved obstacles) are added serially, so the result does
// not depend on the thread count.
template <int Dim, class Term>
void gather_transposed(const PhaseFieldContext<Dim>& ctx, const std::vector<PairValue<Dim>>* table,
                       std::vector<Concentration>& row_buf, std::vector<Concentration>& out, Term term) {
  const Index n = ctx.n, rows = ctx.rows;
  const NeighborList& nb = *ctx.neighbors;
  row_buf.resize(static_cast<size_t>(rows));
#pragma omp parallel for schedule(static) if (parallel_rows(rows))
  for (Index l = 0; l < rows; ++l) {
    Concentration acc = Concentration::Zero();
    for (Index s = nb.offsets[l]; s < nb.offsets[l + 1]; ++s) {
      const Index j = nb.indices[s];
      if (j >= n) continue;  // quadrature over the particles only
      if (table) {
        const PairValue<Dim>& v = (*table)[s];
        term(j, v[0], Vec<Dim>(v.template tail<Dim>()), acc);
        continue;
      }
      const Vec<Dim> r = ctx.domain->displacement(ctx.x[j], ctx.x[l]) * ctx.inv_a;  // (x_l − x_j)/a
      Vec<Dim> grad;
      const double N = shape_pair<Dim>(ctx.cache->b[j], ctx.cache->db[j], r, ctx.V[l], ctx.inv_a, grad);
      term(j, N, grad, acc);
    }
    row_buf[l] = acc;
  }
  out.assign(row_buf.begin(), row_buf.begin() + n);
  for (Index g = n; g < rows; ++g) out[ctx.ghost_source[g - n]] += row_buf[g];
  if (ctx.total > rows) {
    for (Index j = 0; j < n; ++j)
      for (Index s = nb.offsets[j]; s < nb.offsets[j + 1]; ++s) {
        const Index l = nb.indices[s];
        if (l < rows) continue;
        const Vec<Dim> r = ctx.domain->displacement(ctx.x[j], ctx.x[l]) * ctx.inv_a;
        Vec<Dim> grad;
        const double N = shape_pair<Dim>(ctx.cache->b[j], ctx.cache->db[j], r, ctx.V[l], ctx.inv_a, grad);
        term(j, N, grad, out[ctx.ghost_source[l - n]]);
      }
  }
}
}  // namespace

template <int Dim>
void PhaseField<Dim>::prepare(const PhaseFieldContext<Dim>& ctx) {
  // N and ∇N of every neighbor pair, once per step, for every gather of the step (4 per
  // evaluation, up to 64 evaluations per RKL2 super-step). fwd_[s]: row j, neighbor l,
  // N_l(x_j); bwd_[s]: row l, neighbor j (a particle), N_l(x_j) again, seen from the other
  // end. Skipped above kPairCacheBytes (3D, millions of particles): computed on the fly.
  const NeighborList& nb = *ctx.neighbors;
  const Index n = ctx.n, rows = ctx.rows, slots = nb.offsets[rows];
  cached_ = 2.0 * static_cast<double>(slots) * sizeof(PairValue<Dim>) <= kPairCacheBytes;
  if (!cached_) return;
  fwd_.resize(static_cast<size_t>(nb.offsets[n]));
  bwd_.resize(static_cast<size_t>(slots));
#pragma omp parallel for schedule(static) if (parallel_rows(n))
  for (Index j = 0; j < n; ++j)
    for (Index s = nb.offsets[j]; s < nb.offsets[j + 1]; ++s) {
      const Index l = nb.indices[s];
      const Vec<Dim> r = ctx.domain->displacement(ctx.x[j], ctx.x[l]) * ctx.inv_a;  // (x_l − x_j)/a
      Vec<Dim> grad;
      fwd_[s][0] = shape_pair<Dim>(ctx.cache->b[j], ctx.cache->db[j], r, ctx.V[l], ctx.inv_a, grad);
      fwd_[s].template tail<Dim>() = grad;
    }
#pragma omp parallel for schedule(static) if (parallel_rows(rows))
  for (Index l = 0; l < rows; ++l)
    for (Index s = nb.offsets[l]; s < nb.offsets[l + 1]; ++s) {
      const Index j = nb.indices[s];
      if (j >= n) continue;
      const Vec<Dim> r = ctx.domain->displacement(ctx.x[j], ctx.x[l]) * ctx.inv_a;  // (x_l − x_j)/a
      Vec<Dim> grad;
      bwd_[s][0] = shape_pair<Dim>(ctx.cache->b[j], ctx.cache->db[j], r, ctx.V[l], ctx.inv_a, grad);
      bwd_[s].template tail<Dim>() = grad;
    }
}

template <int Dim>
void PhaseField<Dim>::weights(const PhaseFieldParams& /*p*/, const PhaseFieldContext<Dim>& ctx) {
  // w_i = V0_i, the particle's rest volume, in place of the row sum Σ_j N_i(x_j) V_j of
  // the talk's spec (equal on a uniform set, ≈ V_i = J V0_i in general): a constant weight makes
  // Σ_i V0_i c_ik, the amount of each phase, exact to round-off while particles move and
  // compress. With the row sum it conserved only between two moves: measured, a sand
  // block beside water (the README example) lost 2.5 % of its water phase by t = 0.2 s as
  // the weights followed compression and dilation.
  w_.assign(ctx.V0, ctx.V0 + ctx.n);
}

template <int Dim>
void PhaseField<Dim>::gradient(const PhaseFieldContext<Dim>& ctx, const std::vector<Concentration>& q,
                               int K) {
  // grad[j] = Σ_l q_l ∇N_l(x_j) and interp[j] = Σ_l q_l N_l(x_j) at the particles.
  const Index n = ctx.n;
  qw_.resize(static_cast<size_t>(ctx.total));
#pragma omp parallel for schedule(static) if (parallel_rows(ctx.total))
  for (Index k = 0; k < ctx.total; ++k) qw_[k] = k < n ? q[k] : q[ctx.ghost_source[k - n]];
  grad_.resize(static_cast<size_t>(n));
  interp_.resize(static_cast<size_t>(n));
#pragma omp parallel for schedule(static) if (parallel_rows(n))
  for (Index j = 0; j < n; ++j) {
    PhaseGrad<Dim> G = PhaseGrad<Dim>::Zero();
    Concentration h = Concentration::Zero();
    const NeighborList& nb = *ctx.neighbors;
    for (Index s = nb.offsets[j]; s < nb.offsets[j + 1]; ++s) {
      const Index l = nb.indices[s];
      double N;
      Vec<Dim> grad;
      if (cached_) {
        N = fwd_[s][0];
        grad = fwd_[s].template tail<Dim>();
      } else {
        const Vec<Dim> r = ctx.domain->displacement(ctx.x[j], ctx.x[l]) * ctx.inv_a;  // (x_l − x_j)/a
        N = shape_pair<Dim>(ctx.cache->b[j], ctx.cache->db[j], r, ctx.V[l], ctx.inv_a, grad);
      }
      for (int k = 0; k < K; ++k) G.col(k) += qw_[l][k] * grad;
      h += N * qw_[l];
    }
    grad_[j] = G;
    interp_[j] = h;
  }
}

template <int Dim>
void PhaseField<Dim>::apply_operator(const PhaseFieldParams& p, const PhaseFieldContext<Dim>& ctx,
                                     const std::vector<Concentration>& q, int K, const double* scale,
                                     std::vector<Concentration>& out) {
  // out_l = Σ_j V_j s_j ∇N_l(x_j)·∇q(x_j) + (σ/a²)(r_l − Σ_j N_l(x_j) r_j),
  //   r_j = s_j w_j (q_j − q^h(x_j)),  s_j = scale[j] (1 when null),
  // i.e. the weak-form −∇·(s∇q) with its zigzag penalty, in one transposed gather; needs
  // grad_ and interp_ of q from gradient().
  //
  // The penalty: nodal integration sees no gradient in a mode that is even about every
  // particle (the zigzag q = (−1)^i has ∇q(x_i) = 0), so the gradient energy alone let
  // interfaces sharpen onto the lattice (measured: the 1D profile error grew from 0.019
  // to 0.060 between t = 0.2 and 1.5 at 64 cells), and the flux operator let a step
  // diffuse pairwise, two columns at a time. E_s = (σ/2a²) Σ_j w_j (q_j − q^h(x_j))², with
  // q^h the MLS interpolant, charges such modes and is O(a²) for smooth q; the term above
  // is its gradient ∂E_s/∂q_l. It keeps both identities (Σ_l of it is 0, it is symmetric
  // positive semidefinite), so conservation and the energy law stay exact.
  const Index n = ctx.n;
  const double stab = p.stabilization * ctx.inv_a * ctx.inv_a;
  flux_.resize(static_cast<size_t>(n));
  resid_.resize(static_cast<size_t>(n));
#pragma omp parallel for schedule(static) if (parallel_items(n))
  for (Index j = 0; j < n; ++j) {
    const double sj = scale ? scale[j] : 1.0;
    flux_[j] = (ctx.V[j] * sj) * grad_[j];
    resid_[j] = (stab * sj * w_[j]) * (q[j] - interp_[j]);
  }
  const std::vector<PhaseGrad<Dim>>& flux = flux_;
  const std::vector<Concentration>& resid = resid_;
  const bool penalty = stab > 0.0;
  gather_transposed<Dim>(ctx, cached_ ? &bwd_ : nullptr, rows_out_, out,
                         [&flux, &resid, K, penalty](Index j, double N, const Vec<Dim>& grad, Concentration& acc) {
                           for (int k = 0; k < K; ++k) acc[k] += grad.dot(flux[j].col(k));
                           if (penalty) acc -= N * resid[j];
                         });
  if (!penalty) return;
  // resid_ carries σ/a²: out_l += r_l completes r_l − Σ_j N_l(x_j) r_j.
#pragma omp parallel for schedule(static) if (parallel_items(n))
  for (Index l = 0; l < n; ++l) out[l] += resid_[l];
}

template <int Dim>
void PhaseField<Dim>::rate(const PhaseFieldParams& p, const PhaseFieldContext<Dim>& ctx,
                           const std::vector<Concentration>& c, std::vector<Concentration>& out) {
  const Index n = ctx.n;
  const int K = p.phases;
  // w_i μ_ik = w_i f'(c_ik) + κ Σ_j V_j ∇N_i(x_j)·∇c_k(x_j) + stabilization, minus β_i
  gradient(ctx, c, K);
  apply_operator(p, ctx, c, K, nullptr, mu_);
#pragma omp parallel for schedule(static) if (parallel_items(n))
  for (Index i = 0; i < n; ++i) {
    double mean = 0.0;
    for (int k = 0; k < K; ++k) {
      mu_[i][k] = free_energy_df(p, c[i][k]) + p.kappa * mu_[i][k] / w_[i];
      mean += mu_[i][k];
    }
    mean /= K;
    for (int k = 0; k < K; ++k) mu_[i][k] -= mean;  // β: keeps Σ_k ∂c_k/∂t = 0
  }
  // w_i ∂c_ik/∂t = −Σ_j V_j L_j ∇N_i(x_j)·∇μ_k(x_j) − (σ/a²)(stabilization of μ)
  gradient(ctx, mu_, K);
  mobility_.resize(static_cast<size_t>(n));
#pragma omp parallel for schedule(static) if (parallel_items(n))
  for (Index j = 0; j < n; ++j) mobility_[j] = mobility_of(p, c[j]);
  apply_operator(p, ctx, mu_, K, mobility_.data(), out);
#pragma omp parallel for schedule(static) if (parallel_items(n))
  for (Index i = 0; i < n; ++i) out[i] *= -1.0 / w_[i];
}

template <int Dim>
void PhaseField<Dim>::clip(std::vector<Concentration>& c, int K) {
  // Bounds: the update keeps Σ_k c_k = 1 and Σ_i w_i c_ik, but may overshoot [0, 1] near
  // steep interfaces (fourth-order diffusion has no maximum principle). Clamp into [0, 1]
  // and rescale to Σ_k c_k = 1, then give back the amount D_k this moved (w-weighted)
  // where the phases mix: δ_ik = −D_k g_i / Σ_i w_i g_i with g_i = 1 − Σ_k c_ik², which is
  // zero in pure phases and keeps Σ_k δ_ik = 0 (Σ_k D_k = 0). For K = 2 (g = 2c(1 − c))
  // this stays inside [0, 1] whenever the clipped amount is below half the interface
  // content; for K > 2 a few rounds settle it. Σ_i w_i c_ik is kept to round-off.
  const Index n = static_cast<Index>(c.size());
  for (int round = 0; round < 4; ++round) {
    Concentration moved = Concentration::Zero();
    double g_total = 0.0, moved_abs = 0.0;
    Index count = 0;
    for (Index i = 0; i < n; ++i) {  // serial: fixed summation order for any thread count
      bool out = false;
      for (int k = 0; k < K; ++k) out |= c[i][k] < 0.0 || c[i][k] > 1.0;
      if (out) {
        Concentration ci = c[i];
        double sum = 0.0;
        for (int k = 0; k < K; ++k) {
          ci[k] = std::clamp(ci[k], 0.0, 1.0);
          sum += ci[k];
        }
        if (sum > 0.0) ci /= sum; else ci = Concentration::UnitX();
        moved += w_[i] * (ci - c[i]);
        moved_abs += w_[i] * (ci - c[i]).cwiseAbs().sum();
        ++count;
        c[i] = ci;
      }
      g_total += w_[i] * (1.0 - c[i].head(K).squaredNorm());
    }
    if (count == 0) return;
    clipped_ += moved_abs;
    clipped_count_ += count;
    if (!(g_total > 0.0)) return;  // nothing mixed to give the amount back to
#pragma omp parallel for schedule(static) if (parallel_items(n))
    for (Index i = 0; i < n; ++i) {
      const double g = 1.0 - c[i].head(K).squaredNorm();
      if (g > 0.0) c[i] -= (g / g_total) * moved;
    }
  }
}

template <int Dim>
void PhaseField<Dim>::refresh_spectrum(const PhaseFieldParams& p, const PhaseFieldContext<Dim>& ctx) {
  // Power iteration for the largest eigenvalue λ_P of P = W⁻¹ (Gᵀ V G + S) (the discrete
  // −∇² with its stabilization S, self-adjoint in the w-inner product), from a fixed start vector so that the estimate
  // depends on the particle set only (restarts stay exact); the constant null vector is
  // projected out each time. The Rayleigh quotient approaches λ_P from below: `safety`
  // covers the gap.
  const Index n = ctx.n;
  weights(p, ctx);
  std::vector<double> probe(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i)
    probe[i] = static_cast<double>((static_cast<std::uint64_t>(i) * 2654435761u) % 1000u) / 1000.0 - 0.5;
  std::vector<Concentration> v(static_cast<size_t>(n), Concentration::Zero()), Pv;
  double lambda = 0.0;
  for (int it = 0; it < 30; ++it) {
    double wsum = 0.0, mean = 0.0;
    for (Index i = 0; i < n; ++i) { mean += w_[i] * probe[i]; wsum += w_[i]; }
    mean /= wsum;
    double norm = 0.0;
    for (Index i = 0; i < n; ++i) { probe[i] -= mean; norm += w_[i] * probe[i] * probe[i]; }
    if (!(norm > 0.0)) break;
    norm = std::sqrt(norm);
    for (Index i = 0; i < n; ++i) v[i][0] = probe[i] / norm;
    gradient(ctx, v, 1);
    apply_operator(p, ctx, v, 1, nullptr, Pv);
    double rq = 0.0;  // <v, P v>_w = Σ_i v_i (Gᵀ V G v)_i
    for (Index i = 0; i < n; ++i) { rq += v[i][0] * Pv[i][0]; probe[i] = Pv[i][0] / w_[i]; }
    lambda = std::max(lambda, rq);
  }
  lambda_p_ = lambda;
}

template <int Dim>
double PhaseField<Dim>::euler_dt(const PhaseFieldParams& p) const {
  // λ_max ≤ L_max (κ λ_P² + f''_max λ_P) for the operator linearized about any state.
  const double lam = mobility_max(p) * (p.kappa * lambda_p_ * lambda_p_ + free_energy_d2f_max(p) * lambda_p_);
  return lam > 0.0 ? 2.0 * p.safety / lam : 1e300;
}

template <int Dim>
int PhaseField<Dim>::advance(const PhaseFieldParams& p, const PhaseFieldContext<Dim>& ctx,
                             std::vector<Concentration>& c, double dt) {
  const Index n = ctx.n;
  if (n == 0 || !(dt > 0.0)) return 0;
  if (!(lambda_p_ > 0.0)) refresh_spectrum(p, ctx);
  weights(p, ctx);
  const double dt_euler = euler_dt(p);
  int evaluations = 0;
  // A step far below the explicit limit is accurate with one Euler evaluation instead of
  // two RKL2 stages (Euler's error grows with λΔt: at the limit itself, RKL2's two stages
  // were 2.4× closer to a fine reference in the 2D ctest).
  if (p.integrator == PhaseIntegrator::Euler || dt <= 0.25 * dt_euler) {
    const int sub = std::max(1, static_cast<int>(std::ceil(dt / dt_euler * (1.0 - 1e-12))));
    const double h = dt / sub;
    for (int k = 0; k < sub; ++k) {
      rate(p, ctx, c, rate0_);
      ++evaluations;
#pragma omp parallel for schedule(static) if (parallel_items(n))
      for (Index i = 0; i < n; ++i) c[i] += h * rate0_[i];
    }
  } else {
    // RKL2 with s stages per super-step (stages capped, more super-steps beyond that).
    constexpr int kMaxStages = 64;
    const double reach = dt / dt_euler;  // needs (s² + s − 2)/4 ≥ reach
    int s = 2;
    while (s < kMaxStages && (s * s + s - 2) / 4.0 < reach) ++s;
    const int supers = std::max(1, static_cast<int>(std::ceil(reach / ((s * s + s - 2) / 4.0) * (1.0 - 1e-12))));
    const double tau = dt / supers;
    auto b = [](int j) { return j < 2 ? 1.0 / 3.0 : (j * j + j - 2.0) / (2.0 * j * (j + 1.0)); };
    const double w1 = 4.0 / (s * s + s - 2.0);
    for (int super = 0; super < supers; ++super) {
      y0_ = c;
      rate(p, ctx, y0_, rate0_);  // M(Y0)
      ++evaluations;
      y2_ = y0_;                  // Y_{j−2}
      y1_.resize(static_cast<size_t>(n));
#pragma omp parallel for schedule(static) if (parallel_items(n))
      for (Index i = 0; i < n; ++i) y1_[i] = y0_[i] + (b(1) * w1 * tau) * rate0_[i];
      for (int j = 2; j <= s; ++j) {
        const double mu = (2.0 * j - 1.0) / j * b(j) / b(j - 1);
        const double nu = -(j - 1.0) / j * b(j) / b(j - 2);
        const double mut = mu * w1, gt = -(1.0 - b(j - 1)) * mut;
        rate(p, ctx, y1_, rate1_);  // M(Y_{j−1})
        ++evaluations;
#pragma omp parallel for schedule(static) if (parallel_items(n))
        for (Index i = 0; i < n; ++i) {
          const Concentration y = mu * y1_[i] + nu * y2_[i] + (1.0 - mu - nu) * y0_[i] +
                                  (mut * tau) * rate1_[i] + (gt * tau) * rate0_[i];
          y2_[i] = y1_[i];
          y1_[i] = y;
        }
      }
      c = y1_;
    }
  }
  clip(c, p.phases);
  last_evaluations_ = evaluations;
  return evaluations;
}

template <int Dim>
double PhaseField<Dim>::energy(const PhaseFieldParams& p, const PhaseFieldContext<Dim>& ctx,
                               const std::vector<Concentration>& c) {
  const Index n = ctx.n;
  weights(p, ctx);
  gradient(ctx, c, p.phases);
  double e = 0.0;
#pragma omp parallel for reduction(+ : e) schedule(static) if (parallel_items(n))
  for (Index i = 0; i < n; ++i) {
    double bulk = 0.0;
    for (int k = 0; k < p.phases; ++k) bulk += free_energy_f(p, c[i][k]);
    const double jump = (c[i] - interp_[i]).head(p.phases).squaredNorm();
    e += w_[i] * bulk + 0.5 * p.kappa * (ctx.V[i] * grad_[i].leftCols(p.phases).squaredNorm() +
                                         p.stabilization * ctx.inv_a * ctx.inv_a * w_[i] * jump);
  }
  return e;
}

template <int Dim>
Concentration PhaseField<Dim>::total(const PhaseFieldParams& p, const PhaseFieldContext<Dim>& ctx,
                                     const std::vector<Concentration>& c) {
  weights(p, ctx);
  Concentration sum = Concentration::Zero();
  for (Index i = 0; i < ctx.n; ++i) sum += w_[i] * c[i];
  return sum;
}

template class PhaseField<2>;
template class PhaseField<3>;

}  // namespace mlsrk

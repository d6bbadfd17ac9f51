// The implicit step of implicit_step.hpp: tangents, the stiff force F(u), and the solve.
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "mlsrk/core/parallel.hpp"
#include "mlsrk/materials/mixture.hpp"
#include "mlsrk/time_stepping/connected_components.hpp"
#include "mlsrk/time_stepping/implicit_step.hpp"
#include "mlsrk/time_stepping/momentum_projection.hpp"
#include "mlsrk/time_stepping/pass_timer.hpp"
#include "mlsrk/time_stepping/solver.hpp"

namespace mlsrk {

template <int Dim>
void Solver<Dim>::stiff_coefficients(double dt, double theta) {
  const Index n = p_.size(), total = n + ghosts_.size();
  wstiff_a_.resize(static_cast<size_t>(total));
  wstiff_b_.resize(static_cast<size_t>(total));
  wnd_beta_.assign(static_cast<size_t>(total), 0.0);
  const double nd_scale = 1.0 / (nd_kappa_ * nd_C_);
  // tr L(u*) of the explicit update's velocity, the walls' images included.
  wvel_.resize(static_cast<size_t>(total));
  update_patch_spin();
  for (Index k = 0; k < total; ++k) wvel_[k] = k < n ? p_.u[k] : ghost_velocity(k - n);
  std::vector<double> divergence(static_cast<size_t>(n), 0.0);
#pragma omp parallel for schedule(static) if (parallel_rows(n))
  for (Index i = 0; i < n; ++i) {
    if (!materials_[p_.material[i]].fluid()) continue;
    double d = 0.0;
    for (Index s = neighbors_.offsets[i]; s < neighbors_.offsets[i + 1]; ++s)
      d += wvel_[neighbors_.indices[s]].dot(pairs_.G[s]);
    divergence[i] = d;
  }
#pragma omp parallel for schedule(static) if (parallel_items(n))
  for (Index i = 0; i < n; ++i) {
    const MaterialParams& mat = materials_[p_.material[i]];
    const MaterialParams par = mat.phases > 0 ? mix_params(mat, materials_, p_.c[i]) : mat;
    double lambda = 0.0, mu = 0.0;
    if (par.fluid()) {
      // dσ = −p'(J) dJ I with dJ = J tr L Δt: λ_t = K J^{−γ} (Tait), where the fluid
      // carries pressure (a liquid without tension has no stiffness once it separates).
      const double Jr = (plastic_ || mixed_) ? p_.Jr[i] : 1.0;
      const double J = p_.V[i] / (p_.V0[i] * Jr);
      // The active set of the complementarity p ≥ 0: a liquid at its rest volume (J is
      // clamped at 1 for a liquid without tension) is stiff where it is being compressed,
      // tr L(u*) < 0, and free where it expands. With "p > 0" alone a resting column's top
      // row, whose J crosses 1 by 1e-4, flipped between stiff and free and grew a slosh
      // from t = 2 s (Δt = 14 explicit limits).
      const bool active = par.tension || fluid_pressure(par, J) > 0.0 || divergence[i] < 0.0;
      const double stiffness = active ? tangent_moduli(par, J, 1.0).lambda : 0.0;
      // The share s of the pressure on the pair forces takes its share of the stiffness
      // (Gauss–Newton Hessian of the number-density energy: δP = s λ_t δS/S).
      const double s = params_.number_density ? nd_share_[i] : 0.0;
      lambda = (1.0 - s) * stiffness;
      if (s > 0.0) wnd_beta_[i] = theta * s * stiffness * p_.V[i] * p_.V[i] * nd_scale / nd_sum_[i];
    } else {
      const Lame t = tangent_moduli(par, 1.0, p_.Jp[i]);
      lambda = t.lambda;
      mu = t.mu;
    }
    // τ = V [(Δt λ_t + ζ − 2μ_v/d) tr L I + (Δt μ_t + μ_v)(L + Lᵀ)]: the elastic increment
    // over the step and the viscous stress of material.hpp's cauchy_stress.
    wstiff_a_[i] = theta * dt * lambda + par.bulk_viscosity - 2.0 * par.viscosity / Dim;
    wstiff_b_[i] = theta * dt * mu + par.viscosity;
  }
  for (Index k = n; k < total; ++k) {
    const Index src = ghosts_.source[k - n];
    wstiff_a_[k] = wstiff_a_[src];
    wstiff_b_[k] = wstiff_b_[src];
    wnd_beta_[k] = wnd_beta_[src];
  }
  // (W'/r)(x_i − x_j) for every entry of a row next to a pair-force particle.
  nd_pair_vec_.assign(static_cast<size_t>(neighbors_.offsets[n]), Vec<Dim>::Zero());
  nd_spring_.assign(static_cast<size_t>(neighbors_.offsets[n]), 0.0);
  if (!params_.number_density) return;
  const double scale = 1.0 / (nd_kappa_ * nd_C_);
  const double inv_a = 1.0 / correction_params_.a;
#pragma omp parallel for schedule(static) if (parallel_rows(n))
  for (Index i = 0; i < n; ++i) {
    for (Index s = neighbors_.offsets[i]; s < neighbors_.offsets[i + 1]; ++s) {
      const Index j = neighbors_.indices[s];
      if (j == i || (wnd_beta_[i] == 0.0 && wnd_beta_[j] == 0.0)) continue;
      const Vec<Dim> d = domain_.displacement(wx_[j], p_.x[i]);  // x_i − x_j
      const double dwr = wnd_beta_[i] > 0.0 ? nd_dwr_[s] : radial_kernel_derivative_over_r(d.norm(), inv_a);
      nd_pair_vec_[s] = dwr * d;
      // The pair force's own stiffness at its current pressure, f = −c (W'/r) d with c =
      // (P_i V_i² + P_j V_j²)/(κ C) held: radially c W''(r), transversally c W'/r (< 0).
      // The radial part where W'' > 0 joins the operator (it keeps it positive definite);
      // left explicit, it bounded the step at √(ρ/p) Δx. Stored as k with the increment
      // −Δt k (v·(u_i − u_j)) v, v = (W'/r) d.
      const bool fi = wfluid_[i] != 0, fj = wfluid_[j] != 0;
      const double Vi2 = p_.V[i] * p_.V[i], Vj2 = wV_[j] * wV_[j];
      const double c = (fi && fj ? wpair_[i] * Vi2 + wpair_[j] * Vj2 : (fi ? wpair_[i] : wpair_[j]) * (Vi2 + Vj2)) * scale;
      const double q = d.norm() * inv_a, t = 1.0 - 0.5 * q;
      const double w2 = 5.0 * inv_a * inv_a * t * t * (2.0 * q - 1.0);  // W''(r), Wendland C2
      if (c > 0.0 && w2 > 0.0 && dwr != 0.0) nd_spring_[s] = theta * dt * c * w2 / (dwr * dwr * d.squaredNorm());
    }
  }
}

template <int Dim>
void Solver<Dim>::stiff_force(const std::vector<Vec<Dim>>& wvel, double dt, std::vector<Vec<Dim>>& out) {
  const Index n = p_.size(), total = n + ghosts_.size();
  const Mat<Dim> I = Mat<Dim>::Identity();
  wtau_.resize(static_cast<size_t>(total));
  wgnd_.assign(static_cast<size_t>(total), 0.0);
  // τ_k = V_k [a tr L I + b (L + Lᵀ)] with L_k = Σ_j u_j ⊗ ∇N_j(x_k), and the pair-force
  // pressure increment β_k δS_k, δS_k = Δt Σ_j (W'/r)(x_k − x_j)·(u_k − u_j).
#pragma omp parallel for schedule(static) if (parallel_rows(n))
  for (Index k = 0; k < n; ++k) {
    Mat<Dim> L = Mat<Dim>::Zero();
    double dS = 0.0;
    for (Index s = neighbors_.offsets[k]; s < neighbors_.offsets[k + 1]; ++s) {
      const Index j = neighbors_.indices[s];
      L.noalias() += wvel[j] * pairs_.G[s].transpose();
      if (wnd_beta_[k] > 0.0) dS += nd_pair_vec_[s].dot(wvel[k] - wvel[j]);
    }
    wtau_[k] = wV_[k] * (wstiff_a_[k] * L.trace() * I + wstiff_b_[k] * (L + L.transpose()));
    wgnd_[k] = wnd_beta_[k] * dt * dS;
  }
  for (Index k = n; k < total; ++k) {
    const Index src = ghosts_.source[k - n];
    wtau_[k] = ghosts_.stress(k - n, wtau_[src]);
    wgnd_[k] = wgnd_[src];
  }
  // f_i = −Σ_j τ_j ∇N_i(x_j) − Σ_j (β_i δS_i + β_j δS_j)(W'/r)(x_i − x_j).
  out.resize(static_cast<size_t>(n));
#pragma omp parallel for schedule(static) if (parallel_rows(n))
  for (Index i = 0; i < n; ++i) {
    Vec<Dim> f = Vec<Dim>::Zero();
    for (Index s = neighbors_.offsets[i]; s < neighbors_.offsets[i + 1]; ++s) {
      const Index j = neighbors_.indices[s];
      if (j >= rows_) continue;
      f.noalias() -= wtau_[j] * pairs_.G[pairs_.mirror[s]];
      const double g = wgnd_[i] + wgnd_[j];
      if (g != 0.0) f -= g * nd_pair_vec_[s];
      if (nd_spring_[s] > 0.0) f -= (nd_spring_[s] * nd_pair_vec_[s].dot(wvel[i] - wvel[j])) * nd_pair_vec_[s];
    }
    out[i] = f;
  }
}

template <int Dim>
void Solver<Dim>::conserve_implicit_momentum() {
  // The exact δ changes Σ m u and Σ x × m u of a body by what its internal forces give,
  // nothing (Σ_i (M δ − Δt F(δ))_i = Σ_i m_i δ_i, F(rigid δ) = 0); a solution to tolerance
  // ε leaves the residual's net momentum, ε ‖b‖, which on a tumbling body at ε = 1e-4 was
  // 0.2 % of Σ m|u| and 150 % of Σ x × m u over 300 steps. A rigid motion per connected
  // component (in the null space of F, so the residual's norm stays) removes it:
  // δ ← δ − R with R the rigid part of δ − b/m (momentum_projection.hpp). Components
  // touching a wall image or a kinematic particle exchange momentum with them and are
  // left alone.
  //
  // In a piece of a distributed run the labels are made global (a body split over pieces
  // is one component, partition.hpp), a component is external when any piece's owned rows
  // find it so (their neighbour lists are complete), and the projection's sums are global.
  const Index n = p_.size(), own = partition_.rows(n);
  std::vector<Index> label;
  Index components = label_components(n, p_.kinematic, neighbors_, label, pairs_.mirror.data());
  if (partition_.active() && partition_.components) components = partition_.components(label, components);
  std::vector<double> external(static_cast<size_t>(components), 0.0);
  for (Index i = 0; i < own; ++i) {
    if (label[i] < 0) continue;
    for (Index s = neighbors_.offsets[i]; s < neighbors_.offsets[i + 1]; ++s) {
      const Index j = neighbors_.indices[s];
      if (j >= n || p_.kinematic[j]) external[label[i]] = 1.0;
    }
  }
  partition_.global_max(external);
  std::vector<Vec<Dim>> w(static_cast<size_t>(n)), rigid(static_cast<size_t>(n));
  for (Index i = 0; i < n; ++i) {
    if (label[i] >= 0 && external[label[i]] > 0.0) label[i] = -1;
    w[i] = label[i] < 0 ? Vec<Dim>::Zero() : Vec<Dim>(implicit_delta_[i] - implicit_rhs_[i] / p_.m[i]);
    rigid[i] = w[i];
  }
  remove_net_momentum<Dim>(p_.x, p_.m, label, components, !domain_.any_periodic(), w, partition_);
  for (Index i = 0; i < n; ++i) implicit_delta_[i] -= rigid[i] - w[i];
}

template <int Dim>
void Solver<Dim>::implicit_pass(double dt) {
  PassTimer timer(timings_[kImplicit]);
  const Index n = p_.size(), total = n + ghosts_.size();
  const bool parallel = parallel_items(n);
  // A piece of a distributed run: u* of the halo rows from their owners, so that the
  // tangents (the fluids' active set reads tr L(u*)) and b are the single-process ones on
  // every row an owned row reads (the momentum pass leaves the halo's outer rows stale).
  if (partition_.active() && !partition_.refresh)
    throw std::invalid_argument("implicit steps in a piece of a distributed run need the partition's refresh");
  partition_.refresh_halo(p_.u);
  stiff_coefficients(dt, kImplicitTheta);
  // Jacobi preconditioner: the diagonal of M − Δt ∂F/∂u, averaged over the d components.
  implicit_inv_diag_.resize(static_cast<size_t>(n));
#pragma omp parallel for schedule(static) if (parallel_rows(n))
  for (Index i = 0; i < n; ++i) {
    if (p_.kinematic[i]) {
      implicit_inv_diag_[i] = 0.0;
      continue;
    }
    double d = 0.0;
    Vec<Dim> self = Vec<Dim>::Zero();
    for (Index s = neighbors_.offsets[i]; s < neighbors_.offsets[i + 1]; ++s) {
      const Index j = neighbors_.indices[s];
      if (j < rows_) {
        const double g2 = pairs_.G[pairs_.mirror[s]].squaredNorm();
        d += wV_[j] * g2 * (wstiff_a_[j] + (Dim + 1.0) * wstiff_b_[j]) / Dim;
      }
      d += (dt * wnd_beta_[j] + nd_spring_[s]) * nd_pair_vec_[s].squaredNorm() / Dim;
      self += nd_pair_vec_[s];
    }
    d += dt * wnd_beta_[i] * self.squaredNorm() / Dim;
    implicit_inv_diag_[i] = 1.0 / (update_mass(i) + dt * std::max(d, 0.0));
  }
  // b = Δt F(u*) with the walls' images moving as the walls make them (affine), then
  // (M − Δt ∂F/∂u) δ = b for δ = u^{n+1} − u*, the images following δ linearly.
  stiff_force(wvel_, dt, implicit_rhs_);  // wvel_ holds u* (stiff_coefficients)
#pragma omp parallel for schedule(static) if (parallel)
  for (Index i = 0; i < n; ++i) implicit_rhs_[i] = p_.kinematic[i] ? Vec<Dim>::Zero() : Vec<Dim>(dt * implicit_rhs_[i]);
  auto apply = [&](const std::vector<Vec<Dim>>& x, std::vector<Vec<Dim>>& y) {
    // In a piece of a distributed run the halo rows of x are refreshed from their owners
    // (the neighbours' entries change every iteration), before the walls' images of them.
    std::copy(x.begin(), x.end(), wvel_.begin());
    partition_.refresh_halo(wvel_);  // rows [n, total) are set below
    for (Index k = n; k < total; ++k) wvel_[k] = ghosts_.velocity_change(k - n, wvel_[ghosts_.source[k - n]]);
    stiff_force(wvel_, dt, stiff_out_);
    y.resize(static_cast<size_t>(n));
#pragma omp parallel for schedule(static) if (parallel)
    for (Index i = 0; i < n; ++i) y[i] = update_mass(i) * x[i] - dt * stiff_out_[i];
  };
  implicit_delta_.assign(static_cast<size_t>(n), Vec<Dim>::Zero());
  double residual = 0.0;
  const Index its = conjugate_gradient<Dim>(apply, implicit_inv_diag_, implicit_rhs_, implicit_delta_,
                                            params_.implicit_tolerance, params_.implicit_max_iterations,
                                            parallel, residual, partition_);
  Index total_its = its;
  if (!(residual <= params_.implicit_tolerance)) {
    // CG stalled: BiCGSTAB from where it stopped (implicit_step.hpp).
    total_its += bicgstab<Dim>(apply, implicit_inv_diag_, implicit_rhs_, implicit_delta_,
                               params_.implicit_tolerance, params_.implicit_max_iterations, parallel, residual,
                               partition_);
  }
  implicit_stats_.iterations = total_its;
  implicit_stats_.residual = residual;
  implicit_stats_.total_iterations += total_its;
  implicit_stats_.solves += 1;
  if (!(residual <= params_.implicit_tolerance)) {
    std::ostringstream msg;
    msg << "the implicit solve did not converge at step " << steps_ << " (t = " << time_ << " s, dt = " << dt
        << " s): relative residual " << residual << " after " << total_its << " iterations, above implicit_tolerance = "
        << params_.implicit_tolerance << ". Lower cfl or dt_max, or raise implicit_max_iterations";
    throw DivergenceError(msg.str());
  }
  implicit_stats_.max_residual = std::max(implicit_stats_.max_residual, residual);
  if (params_.conservative) conserve_implicit_momentum();
  // The solvers leave the halo rows of δ unmeaningful: the owners' δ, so that u^{n+1} is
  // exact on the halo as after an explicit momentum update (the deformation pass reads it).
  partition_.refresh_halo(implicit_delta_);
#pragma omp parallel for schedule(static) if (parallel)
  for (Index i = 0; i < n; ++i) {
    if (p_.kinematic[i]) continue;
    p_.u[i] += implicit_delta_[i];
    // The boundary pass reads force_ as the step's internal force (contact impulses).
    force_[i] += update_mass(i) * implicit_delta_[i] / dt;
  }
}

template <int Dim>
std::vector<Vec<Dim>> Solver<Dim>::linearized_force(const std::vector<Vec<Dim>>& u, double dt) {
  if (static_cast<Index>(u.size()) != p_.size()) throw std::invalid_argument("linearized_force: one velocity per particle");
  prepare_neighborhoods();
  stress_pass();
  const std::vector<Vec<Dim>> saved = p_.u;
  p_.u = u;  // the active set of stiff_coefficients is read from the velocities
  stiff_coefficients(dt, 1.0);  // the whole linearization (θ = 1)
  p_.u = saved;
  const Index n = p_.size(), total = n + ghosts_.size();
  for (Index k = n; k < total; ++k) wvel_[k] = ghosts_.velocity_change(k - n, u[ghosts_.source[k - n]]);
  for (Index k = 0; k < n; ++k) wvel_[k] = u[k];
  std::vector<Vec<Dim>> out;
  stiff_force(wvel_, dt, out);
  return out;
}

template std::vector<Vec<2>> Solver<2>::linearized_force(const std::vector<Vec<2>>&, double);
template std::vector<Vec<3>> Solver<3>::linearized_force(const std::vector<Vec<3>>&, double);
template void Solver<2>::conserve_implicit_momentum();
template void Solver<3>::conserve_implicit_momentum();
template void Solver<2>::implicit_pass(double);
template void Solver<3>::implicit_pass(double);
template void Solver<2>::stiff_coefficients(double, double);
template void Solver<3>::stiff_coefficients(double, double);
template void Solver<2>::stiff_force(const std::vector<Vec<2>>&, double, std::vector<Vec<2>>&);
template void Solver<3>::stiff_force(const std::vector<Vec<3>>&, double, std::vector<Vec<3>>&);

}  // namespace mlsrk

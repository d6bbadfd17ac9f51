#include "mlsrk/core/parallel.hpp"
#include "mlsrk/time_stepping/pass_timer.hpp"
#include "mlsrk/time_stepping/solver.hpp"

#include "mlsrk/approximation/fused_correction.hpp"
#include "mlsrk/materials/grain_contact.hpp"
#include "mlsrk/materials/material_models.hpp"
#include "mlsrk/materials/return_mapping.hpp"
#include "mlsrk/time_stepping/connected_components.hpp"
#include "mlsrk/time_stepping/momentum_projection.hpp"

#include <algorithm>
#include <chrono>
#include <utility>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <sstream>

namespace mlsrk {

namespace {
// v^{1/d}: sqrt and cbrt are 3-10x cheaper than std::pow, which was 5 % of a 2D step.
template <int Dim>
double root_d(double v) {
  return Dim == 2 ? std::sqrt(v) : std::cbrt(v);
}

template <int Dim>
double pow_d(double v) {
  double r = 1.0;
  for (int k = 0; k < Dim; ++k) r *= v;
  return r;
}
}  // namespace

template <int Dim>
Solver<Dim>::Solver(const SolverParams& params, const PeriodicBox<Dim>& domain,
                    const Vec<Dim>& gravity)
    : params_(params), domain_(domain), gravity_(gravity) {
  check_solver_params(params);
  walls_.box = domain;
  correction_params_.a = params.kernel_scale * params.spacing;
  correction_params_.regularization = params.regularization;
  correction_params_.guard = params.guard;
  number_density_constants<Dim>(params.spacing, correction_params_.a, nd_C_, nd_kappa_);
}

template <int Dim>
int Solver<Dim>::add_material(const MaterialParams& m) {
  if (m.phases < 0 || m.phases > kMaxPhases)
    throw std::invalid_argument("a mixture has 1 to " + std::to_string(kMaxPhases) + " phases");
  for (int k = 0; k < m.phases; ++k) {
    const int j = m.phase_material[k];
    if (j < 0 || j >= static_cast<int>(materials_.size()) || materials_[j].phases != 0 ||
        !may_join_mixture(m.kind, materials_[j].kind))
      throw std::invalid_argument("mixture phase " + std::to_string(k) +
                                  ": unknown material, a mixture, or a kind that may not join a " +
                                  material_model(m.kind).name + " mixture (material_models.hpp)");
  }
  materials_.push_back(m);
  plastic_ = plastic_ || m.plastic();
  mixed_ = mixed_ || m.phases > 0;
  return static_cast<int>(materials_.size()) - 1;
}

template <int Dim>
void Solver<Dim>::add_particles(const std::vector<Vec<Dim>>& x, const std::vector<double>& V,
                                const std::vector<Vec<Dim>>& u, int material, bool kinematic,
                                const std::vector<Concentration>& c, bool lagrangian) {
  if (material < 0 || material >= static_cast<int>(materials_.size()))
    throw std::invalid_argument("unknown material index " + std::to_string(material));
  if (!c.empty() && c.size() != x.size())
    throw std::invalid_argument("concentrations must have one row per particle");
  const MaterialParams& mat = materials_[material];
  if (lagrangian && (mat.flows() || mat.phases > 0))
    throw std::invalid_argument(std::string("formulation \"lagrangian\" is for elastic solids: the material must be "
                                            "a law that keeps its shape (not a fluid or a plastic law), got ") + material_model(mat.kind).name +
                                (mat.phases > 0 ? " mixture" : ""));
  if (lagrangian && params_.implicit)
    throw std::invalid_argument("formulation \"lagrangian\" needs time_integration \"explicit\"");
  for (size_t i = 0; i < x.size(); ++i) {
    const Concentration ci = c.empty() ? Concentration(Concentration::UnitX()) : c[i];
    // The initial concentrations set the rest density ρ⁰_rest = m / V0 (F_r = I at t = 0).
    const double rho = mat.phases > 0 ? mix_params(mat, materials_, ci).density : mat.density;
    p_.append(domain_.wrap(x[i]), u[i], V[i], rho, material, kinematic, ci, lagrangian);
  }
  skin_.invalidate();
}

template <int Dim>
int Solver<Dim>::add_collider(const Collider<Dim>& c) {
  colliders_.push_back(c);
  skin_.invalidate();
  return static_cast<int>(colliders_.size()) - 1;
}

template <int Dim>
void Solver<Dim>::set_walls(bool enabled, Contact contact, double friction) {
  walls_.enabled = enabled;
  walls_.contact = contact;
  walls_.friction = friction;
  skin_.invalidate();
}

template <int Dim>
void Solver<Dim>::set_phase_field(const PhaseFieldParams& p) {
  if (p.enabled && (p.phases < 2 || p.phases > kMaxPhases))
    throw std::invalid_argument("phase field: phases must be 2 to " + std::to_string(kMaxPhases));
  phase_params_ = p;
  phase_.set_laplacian_radius(0.0);
}

template <int Dim>
PhaseFieldContext<Dim> Solver<Dim>::phase_context() const {
  PhaseFieldContext<Dim> ctx;
  ctx.domain = &domain_;
  ctx.inv_a = 1.0 / correction_params_.a;
  ctx.n = p_.size();
  ctx.rows = rows_;
  ctx.total = p_.size() + ghosts_.size();
  ctx.x = wx_.data();
  ctx.V = wV_.data();
  ctx.V0 = p_.V0.data();
  ctx.ghost_source = ghosts_.source.data();
  ctx.neighbors = &neighbors_;
  ctx.cache = &cache_;
  return ctx;
}

template <int Dim>
void Solver<Dim>::phase_field_pass(double dt) {
  PassTimer timer(timings_[kPhaseField]);
  const PhaseFieldContext<Dim> ctx = phase_context();
  phase_.prepare(ctx);
  // The spectrum estimate follows the particle set: renewed when storage is reordered.
  // Not less often even far below the limit: particles that pair up (flowing sand ends
  // with 31 % of them closer than 0.5Δx) raise λ by (Δx/d)², and a stale λ would let an
  // Euler step run unstable.
  const Index interval = params_.reorder_interval > 0 ? params_.reorder_interval : 50;
  if (!(phase_.laplacian_radius() > 0.0) || steps_ % interval == 0)
    phase_.refresh_spectrum(phase_params_, ctx);
  phase_.advance(phase_params_, ctx, p_.c, dt);
  // No silent NaN in the concentrations either (the clip cannot see a NaN).
  stop_if_any([this](Index i) { return !p_.c[i].allFinite(); }, "phase field",
              "non-finite concentrations", dt, "Try a smaller safety or mobility.");
}

template <int Dim>
void Solver<Dim>::prepare_neighborhoods() {
  neighbor_pass();
  volume_pass();
  correction_pass();
}

template <int Dim>
double Solver<Dim>::phase_field_energy() {
  prepare_neighborhoods();
  phase_.prepare(phase_context());
  return phase_.energy(phase_params_, phase_context(), p_.c);
}

template <int Dim>
Concentration Solver<Dim>::phase_field_total() {
  prepare_neighborhoods();
  return phase_.total(phase_params_, phase_context(), p_.c);
}

template <int Dim>
double Solver<Dim>::phase_field_dt() {
  prepare_neighborhoods();
  // A diagnostic: the estimate the steps use is left as it was (restarts stay exact).
  const double kept = phase_.laplacian_radius();
  phase_.prepare(phase_context());
  phase_.refresh_spectrum(phase_params_, phase_context());
  const double dt = phase_.euler_dt(phase_params_);
  phase_.set_laplacian_radius(kept);
  return dt;
}

template <int Dim>
double Solver<Dim>::stable_dt() const {
  double c_max = 0.0, nu_max = 0.0, c_plastic = 0.0;
  for (const auto& m : materials_) {
    c_max = std::max(c_max, m.sound_speed());
    if (m.plastic()) c_plastic = std::max(c_plastic, m.sound_speed());
    nu_max = std::max(nu_max, std::max(m.viscosity, m.bulk_viscosity) / m.density);
  }
  double u_max = 0.0;
  const Index n = p_.size();
#pragma omp parallel for reduction(max : u_max) schedule(static) if (parallel_items(n))
  for (Index i = 0; i < n; ++i) u_max = std::max(u_max, p_.u[i].norm());
  const double h = params_.spacing;
  double dt = params_.dt_max;
  if (params_.implicit) {
    // Pressure, viscosity and elastic stress are implicit (implicit_step.hpp): the motion
    // bounds the step, and the step grows from the explicit limit by at most
    // kImplicitStepGrowth per step (docs/design.md §11.3), so that the flow's velocities
    // build up before the step is long.
    const double ramp = step_bound_ > 0.0 ? kImplicitStepGrowth * step_bound_
                                          : params_.cfl * h / (c_max + u_max);
    dt = std::min(dt, ramp);
    if (u_max > 0.0) dt = std::min(dt, params_.cfl * h / u_max);
    // Plasticity is not implicit: the return mapping follows a step solved with the
    // elastic tangent, and at larger steps that step is an elastic body's (a 2:1 sand
    // column at Δt = 0.01 s ran out 0.32 L0 against 1.93 explicit; a plastic tangent of
    // zero shear made it fluid). Plastic materials keep their elastic wave limit.
    if (c_plastic > 0.0) dt = std::min(dt, params_.cfl * h / (c_plastic + u_max));
  } else {
    if (c_max + u_max > 0.0) dt = std::min(dt, params_.cfl * h / (c_max + u_max));
    // Explicit diffusion: Δt ≤ Δx² / (2 d ν), with a safety factor.
    if (nu_max > 0.0) dt = std::min(dt, 0.5 * h * h / (2.0 * Dim * nu_max));
  }
  const double g = gravity_.norm();
  if (g > 0.0) dt = std::min(dt, 0.25 * std::sqrt(h / g));
  return dt;
}

template <int Dim>
double Solver<Dim>::step(double dt) {
  if (!(dt > 0.0)) {
    dt = stable_dt();
    check_dt(dt);
  }
  return take_step(dt, dt);
}

template <int Dim>
double Solver<Dim>::step(double dt, double bound) {
  if (!(dt > 0.0) || !(bound >= dt))
    throw std::invalid_argument("step(dt, bound) needs 0 < dt <= bound");
  return take_step(dt, bound);
}

template <int Dim>
double Solver<Dim>::max_speed() const {
  const Index own = partition_.rows(p_.size());
  double u_max = 0.0;
#pragma omp parallel for reduction(max : u_max) schedule(static) if (parallel_items(own))
  for (Index i = 0; i < own; ++i) u_max = std::max(u_max, p_.u[i].norm());
  if (partition_.active()) {
    std::vector<double> v{u_max};
    partition_.global_max(v);
    u_max = v[0];
  }
  return u_max;
}

template <int Dim>
double Solver<Dim>::wave_step() const {
  double c_max = 0.0;
  for (const auto& m : materials_) c_max = std::max(c_max, m.sound_speed());
  const double u_max = max_speed();
  return c_max + u_max > 0.0 ? params_.cfl * params_.spacing / (c_max + u_max) : 0.0;
}

template <int Dim>
double Solver<Dim>::take_step(double dt, double bound) {
  step_bound_ = bound;
  if (params_.blending < 1.0) wave_dt_ = wave_step();
  neighbor_pass();
  volume_pass();
  correction_pass();
  stress_pass();
  momentum_pass(dt);
  if (params_.implicit) implicit_pass(dt);
  boundary_pass(dt);
  if (phase_params_.enabled) phase_field_pass(dt);
  deformation_pass(dt);
  if (plastic_ || mixed_) plasticity_pass(dt);
  filter_pass(dt);
  grain_pass(dt);
  advection_pass(dt);
  for (auto& c : colliders_) c.advance(dt);
  time_ += dt;
  ++steps_;
  last_dt_ = dt;
  check_pass();
  return dt;
}

template <int Dim>
Index Solver<Dim>::advance(double until) {
  Index taken = 0;
  // A step within 1e-9 of `until` (relative) would be a round-off sliver: fold it in.
  while (time_ < until * (1.0 - 1e-12) - 1e-15) {
    double dt = stable_dt();
    check_dt(dt);
    const double bound = dt;
    if (time_ + dt * (1.0 + 1e-9) >= until) dt = until - time_;
    take_step(dt, bound);
    ++taken;
  }
  // The loop stops within round-off of `until`: land on it, so that a caller's
  // `while (t < until) advance(until)` cannot spin on a sliver it never closes.
  if (time_ < until) time_ = until;
  return taken;
}

template <int Dim>
void Solver<Dim>::compute_forces() {
  prepare_neighborhoods();
  stress_pass();
  force_gather();
}

template <int Dim>
void Solver<Dim>::neighbor_pass() {
  PassTimer timer(timings_[kNeighbors]);
  const Index n = p_.size();
  const double support = kKernelSupport * correction_params_.a;
  // Cell order keeps neighbors close in memory.
  // (Not in a piece of a distributed run, whose driver keeps the owned rows first.)
  if (params_.reorder_interval > 0 && steps_ % params_.reorder_interval == 0 && !partition_.active()) {
    grid_.build(p_.x.data(), n, 0.5 * support, domain_);
    p_.permute(grid_.order());
    skin_.invalidate();
  }
  ghosts_.build(p_.x, colliders_, walls_, domain_, support);
  const Index total = n + ghosts_.size();
  wx_.resize(static_cast<size_t>(total));
  wV0_.resize(static_cast<size_t>(total));
  wm_.resize(static_cast<size_t>(total));
#pragma omp parallel for schedule(static) if (parallel_items(total))
  for (Index k = 0; k < total; ++k) {
    const Index src = k < n ? k : ghosts_.source[k - n];
    wx_[k] = k < n ? p_.x[k] : ghosts_.x[k - n];
    wV0_[k] = p_.V0[src];
    wm_[k] = p_.m[src];
  }
  // Rows for the particles and the near ghosts only: far ghosts are neighbors of near
  // ghosts, never of particles, so their own correction is never used.
  rows_ = n + ghosts_.near;
  // With a skin the lists are filtered from candidates kept over steps (the same lists).
  // A piece of a distributed run keeps its rows (halo included) between the driver's
  // halo builds, which change them through resize/select (docs/distributed.md).
  const double skin = params_.neighbor_skin;
  if (skin > 0.0 && SkinNeighbors<Dim>::usable(domain_, support * (1.0 + skin))) {
    const bool rebuilt = skin_.update(p_.x, colliders_, walls_, domain_, support, skin, ghosts_, wx_, rows_, neighbors_);
    ++(rebuilt ? neighbor_builds_ : neighbor_reuses_);
  } else {
    grid_.build(wx_.data(), total, 0.5 * support, domain_);  // cells of side a: 5^d scanned
    build_neighbor_list(grid_, wx_.data(), rows_, support, neighbors_);
    sort_neighbor_rows(neighbors_);  // the pair table finds mirrored entries by bisection
    ++neighbor_builds_;
  }
  // Lagrangian bodies: their reference table (rebuilt only when their rows moved) and F
  // from the current positions, before the volume pass reads V = V0 det F.
  if (lagrangian_.update(p_, correction_params_, domain_)) {
    if (partition_.active())
      throw std::invalid_argument("formulation \"lagrangian\" runs in a single process, not distributed");
    lagrangian_.deformation_gradients(p_, domain_);
  }
}

template <int Dim>
void Solver<Dim>::volume_pass() {
  PassTimer timer(timings_[kVolume]);
  const Index n = p_.size();
  const double inv_a = 1.0 / correction_params_.a;
  const double inv_ad = 1.0 / pow_d<Dim>(correction_params_.a);
  const Mat<Dim> I = Mat<Dim>::Identity();
  const bool extended = plastic_ || mixed_;
  nd_share_.assign(static_cast<size_t>(n), 0.0);
  if (params_.number_density) {
    nd_dwr_.resize(static_cast<size_t>(neighbors_.offsets[n]));
    nd_sum_.assign(static_cast<size_t>(n), 0.0);
  }
#pragma omp parallel for schedule(static) if (parallel_items(n))
  for (Index i = 0; i < n; ++i) {
    const MaterialParams& mat = materials_[p_.material[i]];
    // V = V0 det F = V0 J_e J_p J_r (J_p = J_r = 1 unless plastic or mixed).
    const double Jr = extended ? p_.Jr[i] : 1.0;
    double J = p_.F[i].determinant() * Jr;
    if (!mat.fluid()) {
      p_.V[i] = p_.V0[i] * (extended ? J * p_.Jp[i] : J);
      continue;
    }
    const double J_state = J;  // the rate form's J, what F keeps (the blend's without it)
    if (params_.number_density) {
      // V_i = C / Σ_j W_ij over every neighbor (other materials and wall ghosts fill
      // space too): the fluid's J is a function of the configuration (number_density.hpp).
      // Where the neighborhood is one-sided (free surfaces) the sum undercounts, and J
      // blends into its rate-form prediction det F (F advanced by L): a surface particle
      // keeps the small pressure of its depth instead of none, which left the top row
      // free to bunch up (a resting column's top row started a 2e-2 √(gH) slosh at step
      // 14 000), and the same weight is the share of its pressure that acts through the
      // pair forces, the rest through the Galerkin force (whose one-sided RK gradients
      // hold a free surface). One-sidedness: the normalized first moment |Σ W r|/Σ W a
      // (~0 inside, ~0.5 at a flat surface), pairs fully below 0.05, Galerkin above 0.1:
      // with the volume correction's wider 0.1–0.25 ramp the second row from the top was
      // partly on pairs and the top rows still bunched up at step 14 000.
      double sum = 0.0;
      Vec<Dim> first = Vec<Dim>::Zero();
      for (Index s = neighbors_.offsets[i]; s < neighbors_.offsets[i + 1]; ++s) {
        const Vec<Dim> d = domain_.displacement(p_.x[i], wx_[neighbors_.indices[s]]);
        const double r = d.norm();
        const double w = radial_kernel(r, inv_a);
        sum += w;
        first += w * d * inv_a;
        // W'(r)/r for the pair forces of force_gather
        nd_dwr_[s] = radial_kernel_derivative_over_r(r, inv_a);
      }
      nd_sum_[i] = sum;
      const double t = std::clamp((0.1 - first.norm() / sum) / 0.05, 0.0, 1.0);
      const double weight = t * t * (3.0 - 2.0 * t);
      // The reference (number_density.hpp): where the pair forces do not act (weight 0,
      // one-sided) it follows the state's J, and it is kept where they act fully.
      const double raw = nd_C_ / sum / p_.V0[i];
      double& ref = p_.nd_ref[i];
      if (!(ref > 0.0)) ref = J / raw;
      else if (weight < 1.0) ref = std::pow(ref, weight) * std::pow(J / raw, 1.0 - weight);
      // Bounded against the rate form (number_density.hpp, kConfigurationBound): a particle
      // pressed onto its own wall image or into a clump must not see its volume collapse.
      const double J_config = std::clamp(ref * raw, J * kConfigurationBound, J / kConfigurationBound);
      // J = J_F^{1−s} J_config^s with s = θ w (number_density.hpp): the share s of the
      // pressure acts through the pair forces, the rest through the Galerkin force, and F
      // keeps the rate form's J_F (J_state) so that the two stay distinct.
      const double share = (params_.implicit ? kImplicitNumberDensityShare : kNumberDensityShare) * weight;
      J = J * std::pow(J_config / J, share);
      nd_share_[i] = share;
    }
    if (mat.volume_relaxation > 0.0) {
      // Volume correction (docs/design.md §9, pass 2): V_i = V0_i / Σ_j V0_j W_ij, W = Φ/a^d (that is
      // 1/Σ_j W_ij for equal volumes, and right for mixed rest volumes too).
      double sum = 0.0;
      Vec<Dim> first = Vec<Dim>::Zero();
      for (Index s = neighbors_.offsets[i]; s < neighbors_.offsets[i + 1]; ++s) {
        const Index j = neighbors_.indices[s];
        const Vec<Dim> r = domain_.displacement(p_.x[i], wx_[j]) * inv_a;
        const double w = wV0_[j] * kernel_value<Dim>(r);
        sum += w;
        first += w * r;
      }
      // The sum undercounts wherever the neighborhood is one-sided (free surfaces, walls,
      // which have no particles), so it is trusted only where the neighborhood is full:
      // its normalized first moment |Σ W r|/Σ W is ~0 inside and ~0.47 a at a flat
      // boundary. Between 0.1 and 0.25 the corrected J blends into the F-based J.
      const double offset = first.norm() / sum;
      const double t = std::clamp((0.25 - offset) / 0.15, 0.0, 1.0);
      const double weight = t * t * (3.0 - 2.0 * t);
      // Relaxation rather than replacement: J_F carries the acoustics (continuity), the
      // configuration estimate removes its slow drift over ~1/rate steps. Replacing J
      // outright makes the blend zone under a free surface a pressure step.
      if (weight > 0.0) {
        const double J_sum = 1.0 / (sum * inv_ad);
        J *= std::pow(J_sum / J, weight * mat.volume_relaxation);
      }
    }
    // A liquid without tension does not expand: a particle with J_e > 1 has separated from
    // its neighbors and keeps its rest volume.
    double Je = J / Jr;
    if (!mat.tension) Je = std::min(Je, 1.0);
    if (params_.number_density) {
      // F keeps the rate form's J, drawn toward the blend by kRateFormRelaxation per step
      // for the part of their log ratio beyond kRateFormDeadBand (number_density.hpp).
      double excess = std::log(J / J_state);
      excess = excess > 0.0 ? std::max(0.0, excess - kRateFormDeadBand)
                            : std::min(0.0, excess + kRateFormDeadBand);
      double Js = J_state * std::exp(kRateFormRelaxation * excess) / Jr;
      if (!mat.tension) Js = std::min(Js, 1.0);
      p_.F[i] = root_d<Dim>(Js) * I;
    } else {
      // F̃ = (V_i / (V0_i J))^{1/d} F with F volumetric for fluids: F̃_e = J̃_e^{1/d} I.
      p_.F[i] = root_d<Dim>(Je) * I;
    }
    p_.V[i] = p_.V0[i] * Je * Jr;
  }
  fill_ghosts_volume();
}

template <int Dim>
void Solver<Dim>::fill_ghosts_volume() {
  const Index n = p_.size(), total = n + ghosts_.size();
  wV_.resize(static_cast<size_t>(total));
#pragma omp parallel for schedule(static) if (parallel_items(total))
  for (Index k = 0; k < total; ++k) wV_[k] = p_.V[k < n ? k : ghosts_.source[k - n]];
}

template <int Dim>
void Solver<Dim>::fill_ghosts_velocity() {
  const Index n = p_.size(), total = n + ghosts_.size();
  wu_.resize(static_cast<size_t>(total));
  update_patch_spin();
#pragma omp parallel for schedule(static) if (parallel_items(total))
  for (Index k = 0; k < total; ++k) wu_[k] = k < n ? p_.u[k] : ghost_velocity(k - n);
}

template <int Dim>
void Solver<Dim>::update_patch_spin() {
  // Per contact patch (a material within one support of one obstacle with friction), the
  // mass-weighted mean spin W = (L − Lᵀ)/2 of its particles, for ghost_velocity: the
  // body's turning, without the particle-to-particle noise of L on a jittered set (with
  // each particle's own W a jittered block sliding on the floor slowed at 1.12 μg, with
  // the patch's 1.00 μg).
  patch_spin_.clear();
  const int colliders = static_cast<int>(colliders_.size());
  const int faces = walls_.enabled ? 2 * Dim : 0;
  bool any = walls_.enabled && rubs(-1);
  for (int o = 0; o < colliders; ++o) any = any || rubs(o);
  if (!any) return;
  const Index n = p_.size(), own = partition_.rows(n);
  const int mats = static_cast<int>(materials_.size()), keys = (colliders + faces) * mats;
  const double range = kKernelSupport * correction_params_.a;
  std::vector<int> key(static_cast<size_t>(own), -1);
#pragma omp parallel for schedule(static) if (parallel_items(own))
  for (Index i = 0; i < own; ++i) {
    if (p_.kinematic[i]) continue;
    Vec<Dim> nrm;
    double gap;
    const int o = nearest_obstacle(p_.x[i], range, nrm, gap);
    if (o >= 0 && rubs(o < colliders ? o : -1)) key[i] = o * mats + p_.material[i];
  }
  // Serial sums in storage order: the same result for any thread count.
  std::vector<Mat<Dim>> spin(static_cast<size_t>(keys), Mat<Dim>::Zero());
  std::vector<double> mass(static_cast<size_t>(keys), 0.0);
  for (Index i = 0; i < own; ++i) {
    if (key[i] < 0) continue;
    spin[key[i]] += (0.5 * p_.m[i]) * (p_.L[i] - p_.L[i].transpose());
    mass[key[i]] += p_.m[i];
  }
  sum_over_pieces(partition_, spin, mass);
  for (int k = 0; k < keys; ++k)
    if (mass[k] > 0.0) spin[k] /= mass[k];
  patch_spin_ = std::move(spin);
}

template <int Dim>
Vec<Dim> Solver<Dim>::ghost_velocity(Index g) const {
  // The mirror image of the source's velocity (wall_ghosts.hpp), and for a solid at an
  // obstacle with friction (slip or separating, μ > 0) its contact patch's spin W (the
  // mean of (L − Lᵀ)/2, update_patch_spin) carried on to the image point, W (x_g − x_s), instead of mirrored: the mirror of a
  // rotation is the opposite rotation, so near the obstacle the interpolated gradient lost
  // the spin, the rows there did not turn with the body and their shear held it still (a
  // disc on a 20° slope with μ = 0.4 stuck, 0.055 of the rolling acceleration, instead of
  // rolling). A frictionless obstacle keeps the plain mirror (there the spin term made a
  // spinning disc lose its spin faster), and so does a fluid: its free slip is zero
  // vorticity at the wall.
  const Index src = ghosts_.source[g];
  const Vec<Dim> v = ghosts_.velocity(g, p_.u[src]);
  const int o = ghosts_.obstacle(g);
  if (patch_spin_.empty() || !rubs(o) || materials_[p_.material[src]].fluid()) return v;
  // the patch: a collider's, or the one face a wall image mirrors (none at edges, corners)
  int patch = o;
  if (o < 0) {
    const Vec<Dim>& nrm = ghosts_.normal[g];
    int faces = 0;
    for (int k = 0; k < Dim; ++k)
      if (nrm[k] != 0.0) {
        ++faces;
        patch = static_cast<int>(colliders_.size()) + 2 * k + (nrm[k] > 0.0 ? 0 : 1);
      }
    if (faces != 1) return v;
  }
  const Mat<Dim>& W = patch_spin_[static_cast<size_t>(patch) * materials_.size() + p_.material[src]];
  return v + W * domain_.displacement(p_.x[src], ghosts_.x[g]);
}

template <int Dim>
void Solver<Dim>::correction_pass() {
  PassTimer timer(timings_[kCorrection]);
  // b, ∂b and the pair table in one pass over the pairs (fused_correction.hpp).
  pairs_.keep_kernel = params_.filter > 0.0;
  correct_and_tabulate<Dim>(correction_params_, domain_, wx_.data(), wV_.data(), rows_, neighbors_,
                            params_.conservative, cache_, pairs_);
}

template <int Dim>
Mat<Dim> Solver<Dim>::stress_F(Index i) const {
  // A number-density fluid's pressure follows its volume V = V0 J J_r (the blend of the
  // rate form kept in F with the configuration's J, volume_pass); F keeps the rate form.
  if (!params_.number_density || !materials_[p_.material[i]].fluid()) return p_.F[i];
  const double Jr = (plastic_ || mixed_) ? p_.Jr[i] : 1.0;
  return root_d<Dim>(p_.V[i] / (p_.V0[i] * Jr)) * Mat<Dim>::Identity();
}

template <int Dim>
void Solver<Dim>::stress_pass() {
  PassTimer timer(timings_[kStress]);
  const Index n = p_.size();
  pressure_.resize(static_cast<size_t>(n));
  // The implicit step integrates the viscous stress itself (implicit_step.hpp).
  const Mat<Dim> no_rate = Mat<Dim>::Zero();
  auto rate = [&](Index i) -> const Mat<Dim>& { return params_.implicit ? no_rate : p_.L[i]; };
  if (plastic_ || mixed_) {
    // Plastic stress from F_e and J_p, parameters mixed from c, volume J_e J_p J_r.
#pragma omp parallel for schedule(static) if (parallel_items(n))
    for (Index i = 0; i < n; ++i) {
      const MaterialParams& mat = materials_[p_.material[i]];
      const MaterialParams& par = mat.phases > 0 ? mix_params(mat, materials_, p_.c[i]) : mat;
      p_.sigma[i] = cauchy_stress<Dim>(par, stress_F(i), rate(i), p_.Jp[i], p_.Jp[i] * p_.Jr[i]);
      pressure_[i] = -p_.sigma[i].trace() / Dim;
    }
  } else {
#pragma omp parallel for schedule(static) if (parallel_items(n))
    for (Index i = 0; i < n; ++i) {
      p_.sigma[i] = cauchy_stress<Dim>(materials_[p_.material[i]], stress_F(i), rate(i));
      pressure_[i] = -p_.sigma[i].trace() / Dim;
    }
  }
  const Index total = n + ghosts_.size();
  wsigma_.resize(static_cast<size_t>(total));
#pragma omp parallel for schedule(static) if (parallel_items(total))
  for (Index k = 0; k < total; ++k) {
    // A Lagrangian body's stress acts through its reference table alone (total_lagrangian.hpp):
    // not on its current neighbours, nor through its wall images (walls hold it by the
    // contact conditions).
    const Index src = k < n ? k : ghosts_.source[k - n];
    if (p_.lagrangian[src]) {
      wsigma_[k].setZero();
      continue;
    }
    if (k < n) {
      wsigma_[k] = p_.sigma[k];
      continue;
    }
    // Mirrored stress plus the hydrostatic difference across the wall, ∇p = ρg
    // (Adami et al. 2012), so that a column at rest is in balance up to its first row.
    const double rho = p_.m[src] / p_.V[src];
    // Only the compressive side: a ghost above a particle (a ceiling) would otherwise
    // pull it up with a tension that no liquid has.
    const double shift = std::max(0.0, rho * gravity_.dot(ghosts_.x[k - n] - p_.x[src]));
    wsigma_[k] = ghosts_.stress(k - n, p_.sigma[src]) - shift * Mat<Dim>::Identity() +
                 sticky_shear_extrapolation(k - n, src);
  }
  // With the number-density pressure, a fluid row's pressure leaves the Galerkin stress
  // and acts through pair forces (number_density.hpp).
  wpair_.assign(static_cast<size_t>(total), 0.0);
  if (params_.number_density) {
    wfluid_.resize(static_cast<size_t>(total));
#pragma omp parallel for schedule(static) if (parallel_items(total))
    for (Index k = 0; k < total; ++k) {
      const Index src = k < n ? k : ghosts_.source[k - n];
      wfluid_[k] = materials_[p_.material[src]].fluid();
      if (!wfluid_[k]) continue;
      const double share = nd_share_[src] * (-wsigma_[k].trace() / Dim);
      wpair_[k] = share;
      wsigma_[k] += share * Mat<Dim>::Identity();
    }
  }
}

template <int Dim>
Mat<Dim> Solver<Dim>::sticky_shear_extrapolation(Index g, Index src) const {
  // A viscous fluid's sticky image: its shear stress continued linearly through the wall
  // instead of mirrored evenly. The image's own (the particle's σ) makes the stress
  // gradient vanish across the wall, so the first row felt about half the wall's shear
  // traction (Poiseuille flow: 1.35× too fast at 20 rows). The wall-normal derivative of
  // the velocity at the wall, from the quadratic through the wall's velocity v_w and the
  // particle's u and L n at distance d, is 2(u − v_w)/d − L n; the stress continued
  // linearly to the image (at −d) is then σ + 4μ sym2(Δ_t ⊗ n), Δ = (u − v_w)/d − L n
  // (tangential part), exact for a quadratic profile.
  const MaterialParams& mat = materials_[p_.material[src]];
  if (!ghosts_.sticky[g] || !mat.fluid() || !(mat.viscosity > 0.0)) return Mat<Dim>::Zero();
  const Vec<Dim> gap = p_.x[src] - ghosts_.x[g];
  const double two_d = gap.norm();
  if (!(two_d > 0.0)) return Mat<Dim>::Zero();
  const Vec<Dim> nrm = gap / two_d;
  Vec<Dim> delta = (p_.u[src] - ghosts_.wall_velocity[g]) / (0.5 * two_d) - p_.L[src] * nrm;
  delta -= delta.dot(nrm) * nrm;
  return 4.0 * mat.viscosity * (delta * nrm.transpose() + nrm * delta.transpose());
}

template <int Dim>
inline Vec<Dim> Solver<Dim>::pair_pressure_force(Index i, Index s) const {
  // f_i = −Σ_j (p_i V_i² + p_j V_j²) W'(r_ij) e_ij / (κ C) (number_density.hpp); a
  // neighbor of another material takes the fluid particle's pressure.
  // W'(r)/r comes from the volume pass for fluid rows (nd_dwr_), and is evaluated here
  // for the rows of other materials next to a fluid.
  const Index j = neighbors_.indices[s];
  const bool fluid_i = wfluid_[i] != 0, fluid_j = wfluid_[j] != 0;
  if (!fluid_i && !fluid_j) return Vec<Dim>::Zero();
  const double Pi = wpair_[i], Vi2 = p_.V[i] * p_.V[i];
  const double Pj = wpair_[j], Vj2 = wV_[j] * wV_[j];
  const double term = fluid_i && fluid_j ? Pi * Vi2 + Pj * Vj2 : (fluid_i ? Pi : Pj) * (Vi2 + Vj2);
  if (term == 0.0) return Vec<Dim>::Zero();
  const Vec<Dim> d = domain_.displacement(wx_[j], p_.x[i]);  // x_i − x_j
  const double dwr = fluid_i ? nd_dwr_[s] : radial_kernel_derivative_over_r(d.norm(), 1.0 / correction_params_.a);
  return -(term * dwr * (1.0 / (nd_kappa_ * nd_C_))) * d;
}

template <int Dim>
void Solver<Dim>::force_gather() {
  const Index n = p_.size();
  force_.resize(static_cast<size_t>(n));
  lumped_.resize(static_cast<size_t>(n));
  // f_i = −Σ_j σ_j ∇N_i(x_j) V_j (docs/design.md §2): ∇N_i(x_j) is the mirrored entry of
  // the pair table. Σ_i f_i = 0 because Σ_i ∇N_i(x_j) = 0, and Σ_i x_i × f_i = 0 because
  // Σ_i (x_i − x_j) ⊗ ∇N_i(x_j) = I and σ is symmetric.
  const bool number_density = params_.number_density;
#pragma omp parallel for schedule(static) if (parallel_rows(n))
  for (Index i = 0; i < n; ++i) {
    Vec<Dim> f = Vec<Dim>::Zero();
    double mass = 0.0;
    // One sweep over the row: the Galerkin term through the mirrored entry, and the
    // number-density pair force (inlined; a second sweep with an out-of-line call per
    // pair cost a third of the momentum pass in 3D).
    for (Index s = neighbors_.offsets[i]; s < neighbors_.offsets[i + 1]; ++s) {
      const Index j = neighbors_.indices[s];
      if (j < rows_) {  // a far ghost has no row (only around strongly curved obstacles)
        const Index t = pairs_.mirror[s];
        f -= (wsigma_[j] * pairs_.G[t]) * wV_[j];
        mass += pairs_.N[t] * wm_[j];
      }
      if (number_density && j != i) f += pair_pressure_force(i, s);
    }
    force_[i] = f;
    lumped_[i] = mass;
  }
  grain_stiffness();
  if (grains_) {
    // The grain contacts' spring (grain_contact.hpp): central and antisymmetric.
    const double r0 = GrainContact::reach * params_.spacing;
#pragma omp parallel for schedule(static) if (parallel_rows(n))
    for (Index i = 0; i < n; ++i) {
      const double ki = grain_k_[p_.material[i]];
      if (ki == 0.0) continue;
      for (Index s = neighbors_.offsets[i]; s < neighbors_.offsets[i + 1]; ++s) {
        const Index j = neighbors_.indices[s];
        if (j >= n || j == i || grain_k_[p_.material[j]] == 0.0) continue;
        const double k = 0.5 * (ki + grain_k_[p_.material[j]]);
        force_[i] += GrainContact::spring<Dim>(domain_.displacement(p_.x[j], p_.x[i]), k, r0);
      }
    }
  }
  if (lagrangian_.active()) {
    // f_i = −Σ_j V0_j P_j ∇_X N_i(X_j) and the hourglass control (total_lagrangian.hpp)
    std::vector<double> E(materials_.size());
    for (size_t k = 0; k < materials_.size(); ++k) {
      const MaterialParams& m = materials_[k];
      E[k] = m.mu * (3.0 * m.lambda + 2.0 * m.mu) / (m.lambda + m.mu);
    }
    lagrangian_.add_forces(p_, domain_, correction_params_.a, params_.hourglass, E, force_);
  }
}

template <int Dim>
double Solver<Dim>::update_mass(Index i) const {
  // Conservative: the particle mass, with which Σ m u changes only by Σ f = 0. The talk's
  // lumped row sum Σ_j N_i(x_j) m_j spans 0.43–1.51 m_i on a jittered body (Σ m u drifts
  // 1–4 % per 100 steps) and is guarded where the neighborhood is thin.
  return params_.conservative ? p_.m[i] : std::max(lumped_[i], params_.mass_floor * p_.m[i]);
}

template <int Dim>
void Solver<Dim>::momentum_pass(double dt) {
  PassTimer timer(timings_[kMomentum]);
  force_gather();
  const Index n = p_.size();
  const double keep = 1.0 / (1.0 + params_.damping * dt);  // 1 without damping
#pragma omp parallel for schedule(static) if (parallel_items(n))
  for (Index i = 0; i < n; ++i) {
    if (p_.kinematic[i]) continue;
    p_.u[i] = (p_.u[i] + (force_[i] / update_mass(i) + gravity_) * dt) * keep;
  }
}

template <int Dim>
Vec<Dim> Solver<Dim>::constrain(Index i, Vec<Dim> v) const {
  // The normal conditions only: Coulomb friction acts per contact patch (coulomb_friction).
  // A fluid particle is not pinned: its centre lies half a spacing off the wall, where
  // the flow is not at rest (Poiseuille flow, 20 rows: pinning the first rows gave 4.2 %
  // error against 1.6 %; benchmarks/poiseuille.py).
  const double contact = contact_reach(i);
  const double touching = params_.contact_distance * params_.spacing;
  const Vec<Dim>& x = p_.x[i];
  const bool pin = pinnable(i);
  Vec<Dim> n;
  auto meet = [&](const Collider<Dim>& c, double d) {
    if (touches(d, n, touching, contact)) v = c.apply(v, n, pin);
  };
  for (const auto& c : colliders_) meet(c, c.distance(x, n));
  if (walls_.enabled) {
    const Collider<Dim> w = walls_.as_collider();
    meet(w, walls_.distance(x, n));
  }
  return v;
}

template <int Dim>
double Solver<Dim>::contact_reach(Index i) const {
  // A lone particle (at most d real neighbours in its support 2a) meets its own wall image
  // once it is within a of the obstacle, and the pair's stresses repel it before it gets
  // to contact_distance: a sand grain dropped on a sticky floor bounced back at 0.95 of its
  // impact speed, forever, and flung grains skated over the floor (docs/design.md §6).
  // A lone particle that is not a fluid gets the contact conditions from 1.2 a instead, so
  // that it lands. Fluids keep contact_distance (measured: no fewer lone droplets).
  const double contact = params_.contact_distance * params_.spacing;
  const double reach = 1.2 * correction_params_.a;
  if (!(reach > contact) || !pinnable(i)) return contact;
  const Vec<Dim>& x = p_.x[i];
  Vec<Dim> nrm;
  bool near = walls_.enabled && walls_.distance(x, nrm) < reach;
  for (size_t k = 0; k < colliders_.size() && !near; ++k) near = colliders_[k].distance(x, nrm) < reach;
  if (!near) return contact;
  const Index n = p_.size();
  const double support2 = 4.0 * correction_params_.a * correction_params_.a;
  int others = 0;
  for (Index s = neighbors_.offsets[i]; s < neighbors_.offsets[i + 1]; ++s) {
    const Index j = neighbors_.indices[s];  // j ≥ n: a wall image, not a neighbour
    if (j < n && j != i && domain_.displacement(p_.x[j], p_.x[i]).squaredNorm() < support2 && ++others > Dim)
      return contact;
  }
  return reach;
}

template <int Dim>
bool Solver<Dim>::pinnable(Index i) const {
  return !materials_[p_.material[i]].fluid();
}

template <int Dim>
bool Solver<Dim>::sticks(Index i) const {
  if (!pinnable(i)) return false;
  const double contact = contact_reach(i);
  const double touching = params_.contact_distance * params_.spacing;
  const Vec<Dim>& x = p_.x[i];
  Vec<Dim> n;
  for (const auto& c : colliders_)
    if (c.contact == Contact::Sticky && touches(c.distance(x, n), n, touching, contact)) return true;
  return walls_.enabled && walls_.contact == Contact::Sticky &&
         touches(walls_.distance(x, n), n, touching, contact);
}

template <int Dim>
bool Solver<Dim>::touches(double d, const Vec<Dim>& n, double touching, double reach) const {
  // Beyond contact_distance (a lone particle's reach, contact_reach) only an obstacle
  // beneath the particle (its normal against gravity) holds it: the reach lands grains on
  // floors and slopes. Under a ceiling or beside a wall it held grains that should fall:
  // one under a lifted slip gate rode up with it, 1 Δx below its face (the slip condition
  // is two-sided), and stood as a stray grain over benchmarks/sand_repose.py's heaps.
  return d < touching || (d < reach && n.dot(gravity_) < 0.0);
}

template <int Dim>
int Solver<Dim>::nearest_obstacle(const Vec<Dim>& x, double range, Vec<Dim>& normal, double& distance) const {
  int best_id = -1;
  double best = range;
  Vec<Dim> nrm;
  for (size_t k = 0; k < colliders_.size(); ++k) {
    const double phi = colliders_[k].distance(x, nrm);
    if (phi < best) { best = phi; normal = nrm; best_id = static_cast<int>(k); }
  }
  if (walls_.enabled) {
    const double phi = walls_.distance(x, nrm);
    if (phi < best) {
      best = phi;
      normal = nrm;
      // wall faces after the colliders: 2 per axis, the low side first
      int axis = 0;
      for (int k = 1; k < Dim; ++k)
        if (std::abs(nrm[k]) > std::abs(nrm[axis])) axis = k;
      best_id = static_cast<int>(colliders_.size()) + 2 * axis + (nrm[axis] > 0.0 ? 0 : 1);
    }
  }
  distance = best;
  return best_id;
}

template <int Dim>
void Solver<Dim>::boundary_pass(double dt) {
  PassTimer timer(timings_[kBoundary]);
  const Index n = p_.size();
  if (!colliders_.empty() || walls_.enabled) {
    const double range = kKernelSupport * correction_params_.a;
    contact_id_.assign(static_cast<size_t>(n), -1);
    contact_normal_.resize(static_cast<size_t>(n));
    contact_gap_.resize(static_cast<size_t>(n));
    contact_impulse_.resize(static_cast<size_t>(n));
#pragma omp parallel for schedule(static) if (parallel_items(n))
    for (Index i = 0; i < n; ++i) {
      if (p_.kinematic[i]) continue;
      contact_id_[i] = nearest_obstacle(p_.x[i], range, contact_normal_[i], contact_gap_[i]);
      const Vec<Dim> before = p_.u[i];
      p_.u[i] = constrain(i, p_.u[i]);
      contact_impulse_[i] = p_.m[i] * (p_.u[i] - before);
    }
    coulomb_friction(dt);
  }
  fill_ghosts_velocity();
}

template <int Dim>
bool Solver<Dim>::rubs(int o) const {
  if (o >= 0) return colliders_[o].contact != Contact::Sticky && colliders_[o].friction > 0.0;
  return walls_.contact != Contact::Sticky && walls_.friction > 0.0;
}

template <int Dim>
void Solver<Dim>::obstacle_push() {
  // An obstacle acts on the particles through its mirror ghosts (wall_ghosts.hpp). Ghost
  // g's share of the internal forces on particle i is σ_i V_i ∇N_g(x_i) − σ_g V_g ∇N_i(x_g)
  // (plus the pair pressure force between them): summed over every ghost it is Σ_i f_i
  // exactly, because Σ_j ∇N_j(x_q) = 0 in every row (pair_table.hpp), so the bodies'
  // internal forces cancel and what is left is what the obstacles deliver. Counted for
  // the particles this piece owns, so that each pair counts once over the pieces.
  const Index n = p_.size(), near = ghosts_.near, own = partition_.rows(n);
  const int mats = static_cast<int>(materials_.size());
  ghost_push_.assign(static_cast<size_t>(near * mats), Vec<Dim>::Zero());
#pragma omp parallel for schedule(static) if (parallel_items(near))
  for (Index g = 0; g < near; ++g) {
    if (!rubs(ghosts_.obstacle(g))) continue;
    const Index row = n + g;
    for (Index t = neighbors_.offsets[row]; t < neighbors_.offsets[row + 1]; ++t) {
      const Index i = neighbors_.indices[t];
      if (i >= own || p_.kinematic[i]) continue;
      const Index s = pairs_.mirror[t];  // the entry of row i for g
      Vec<Dim> f = (wsigma_[i] * pairs_.G[s]) * wV_[i] - (wsigma_[row] * pairs_.G[t]) * wV_[row];
      if (params_.number_density) f += pair_pressure_force(i, s);
      // as momentum: the update divides the force by update_mass (1 when conservative)
      ghost_push_[g * mats + p_.material[i]] += f * (p_.m[i] / update_mass(i));
    }
  }
}

template <int Dim>
void Solver<Dim>::coulomb_friction(double dt) {
  // Coulomb friction per contact patch (a material touching one obstacle: a collider or
  // one face of the domain), the same for walls and colliders. The patch's normal impulse
  // J_n is what the obstacle delivered in this step, summed before it is rectified: its
  // ghosts' push on the material (obstacle_push) and its contact conditions' impulses.
  // The friction impulse μ max(J_n, 0) is shared by the patch's contact particles in
  // proportion to their mass, against each one's tangential velocity relative to the
  // obstacle and at most stopping it. Per particle and rectified, a sliding elastic
  // block's friction depended on its height (0.52–2.6 μg); with J_n summed over the
  // contact particles alone, a collider's friction carried only their weight (a block of
  // 5–20 rows slowed at 0.4–0.1 μg, and balls slid instead of rolling).
  const Index n = p_.size();
  const int colliders = static_cast<int>(colliders_.size());
  const int faces = walls_.enabled ? 2 * Dim : 0;
  const int obstacles = colliders + faces;
  const int mats = static_cast<int>(materials_.size());
  auto friction_of = [&](int o) {
    const bool wall = o >= colliders;
    const Contact contact = wall ? walls_.contact : colliders_[o].contact;
    if (contact == Contact::Sticky) return 0.0;
    return wall ? walls_.friction : colliders_[o].friction;
  };
  bool any = false;
  for (int o = 0; o < obstacles; ++o) any = any || friction_of(o) > 0.0;
  if (!any) return;
  obstacle_push();
  // Serial sums in storage order: the same result for any thread count.
  std::vector<double> Jn(static_cast<size_t>(obstacles * mats), 0.0);
  std::vector<double> Mc(static_cast<size_t>(obstacles * mats), 0.0);
  std::vector<double> slip(static_cast<size_t>(obstacles * mats * Dim), 0.0);  // Σ m s_t
  for (Index g = 0; g < ghosts_.near; ++g) {
    const int o = ghosts_.obstacle(g);
    const Vec<Dim>& nrm = ghosts_.normal[g];
    for (int m = 0; m < mats; ++m) {
      const Vec<Dim>& push = ghost_push_[g * mats + m];
      if (o >= 0) {
        Jn[o * mats + m] += push.dot(nrm) * dt;
        continue;
      }
      // a wall image pushes each face it mirrors along that face's normal
      for (int k = 0; k < Dim; ++k)
        if (nrm[k] != 0.0) Jn[(colliders + 2 * k + (nrm[k] > 0.0 ? 0 : 1)) * mats + m] += push[k] * nrm[k] * dt;
    }
  }
  // A distributed run sums over its owned rows, then over the pieces (partition.hpp).
  const Index own = partition_.rows(n);
  for (Index i = 0; i < own; ++i) {
    const int o = contact_id_[i];
    if (o < 0) continue;
    const int key = o * mats + p_.material[i];
    Mc[key] += p_.m[i];
    Jn[key] += contact_impulse_[i].dot(contact_normal_[i]);
    const Vec<Dim> s = surface_slip(i, o < colliders ? colliders_[o].velocity : Vec<Dim>::Zero());
    for (int k = 0; k < Dim; ++k) slip[key * Dim + k] += p_.m[i] * s[k];
  }
  sum_over_pieces(partition_, Jn, Mc, slip);
#pragma omp parallel for schedule(static) if (parallel_items(n))
  for (Index i = 0; i < n; ++i) {
    const int o = contact_id_[i];
    if (o < 0) continue;
    const double mu = friction_of(o);
    const int key = o * mats + p_.material[i];
    if (!(mu > 0.0) || !(Jn[key] > 0.0)) continue;
    // The patch's mean slip S; the same velocity change −min(|S|, μ J_n / M_c) S/|S| for
    // every particle of the patch (on its tangent plane).
    Vec<Dim> S;
    for (int k = 0; k < Dim; ++k) S[k] = slip[key * Dim + k] / Mc[key];
    const double t = S.norm();
    if (!(t > 0.0)) continue;
    const double dv = std::min(t, mu * Jn[key] / Mc[key]);
    const Vec<Dim>& nrm = contact_normal_[i];
    const Vec<Dim> St = S - S.dot(nrm) * nrm;
    p_.u[i] -= St * (dv / t);
  }
}

template <int Dim>
Vec<Dim> Solver<Dim>::surface_slip(Index i, const Vec<Dim>& obstacle_velocity) const {
  // The tangential velocity, relative to the obstacle, of the body's surface at the foot
  // x_i − φ n of contact particle i, u_i − φ L_i n to first order. Friction stops the
  // patch's mean slip at the surface, not each particle's own tangential velocity: the
  // rows of a rolling body above the contact move at ω φ, and stopping them one by one
  // clamped a whole layer 2a thick to the obstacle (a disc on a slope stuck or rolled
  // against a resistance).
  const Vec<Dim>& nrm = contact_normal_[i];
  const Vec<Dim> rel = p_.u[i] - obstacle_velocity - contact_gap_[i] * (p_.L[i] * nrm);
  return rel - rel.dot(nrm) * nrm;
}

template <int Dim>
void Solver<Dim>::deformation_pass(double dt) {
  PassTimer timer(timings_[kDeformation]);
  const Index n = p_.size();
  uh_.resize(static_cast<size_t>(n));
  wall_pull_.resize(static_cast<size_t>(n));
  const Mat<Dim> I = Mat<Dim>::Identity();
  // L_i = Σ_j u_j ⊗ ∇N_j(x_i) and u^h(x_i) = Σ_j N_j(x_i) u_j share one gather at x_i.
#pragma omp parallel for schedule(static) if (parallel_rows(n))
  for (Index i = 0; i < n; ++i) {
    if (p_.lagrangian[i]) continue;  // from the reference table below; F from the positions
    Mat<Dim> L = Mat<Dim>::Zero();
    Vec<Dim> uh = Vec<Dim>::Zero();
    Vec<Dim> pull = Vec<Dim>::Zero();  // the walls' share of u^h − u (advection_pass)
    for (Index s = neighbors_.offsets[i]; s < neighbors_.offsets[i + 1]; ++s) {
      const Index j = neighbors_.indices[s];
      L.noalias() += wu_[j] * pairs_.G[s].transpose();
      uh.noalias() += pairs_.N[s] * wu_[j];
      if (j >= n || p_.kinematic[j]) pull.noalias() += pairs_.N[s] * (wu_[j] - p_.u[i]);
    }
    p_.L[i] = L;
    uh_[i] = uh;
    wall_pull_[i] = pull;
    // F^{n+1} = (I + L Δt) F^n; fluids keep F volumetric.
    Mat<Dim> F = (I + dt * L) * p_.F[i];
    if (materials_[p_.material[i]].fluid())
      F = root_d<Dim>(std::abs(F.determinant())) * I;
    p_.F[i] = F;
  }
  if (lagrangian_.active()) lagrangian_.velocity_gradients(p_, uh_, wall_pull_);
}

template <int Dim>
void Solver<Dim>::plasticity_pass(double dt) {
  PassTimer timer(timings_[kPlasticity]);
  const Index n = p_.size();
#pragma omp parallel for schedule(static) if (parallel_items(n))
  for (Index i = 0; i < n; ++i) {
    const MaterialParams& mat = materials_[p_.material[i]];
    if (mat.phases > 0) {
      const MaterialParams par = mix_params(mat, materials_, p_.c[i]);
      // F = F_e F_p F_r with F_r = (ρ⁰_rest/ρ_rest(c))^{1/d} I: when c changes the rest
      // volume, the total F is unchanged, so F_e absorbs (J_r^old / J_r^new)^{1/d}.
      const double Jr = (p_.m[i] / p_.V0[i]) / par.density;
      if (Jr != p_.Jr[i]) {
        p_.F[i] *= std::pow(p_.Jr[i] / Jr, 1.0 / Dim);
        p_.Jr[i] = Jr;
      }
      if (par.plastic()) return_mapping<Dim>(par, dt, p_.F[i], p_.Jp[i]);
    } else if (mat.plastic()) {
      return_mapping<Dim>(mat, dt, p_.F[i], p_.Jp[i]);
      if (grains_ && grain_k_[p_.material[i]] > 0.0 && loose_grain(i)) {
        // Out of contact a grain carries no stress: F_e = R S becomes R (grain_contact.hpp).
        const Svd<Dim> sv = signed_svd(p_.F[i]);
        p_.F[i] = sv.U * sv.V.transpose();
      }
    }
  }
}

template <int Dim>
void Solver<Dim>::shifting_velocities(double dt) {
  if (!(params_.shifting > 0.0)) return;  // advection_pass reads shift_ only when on
  const Index n = p_.size();
  shift_.assign(static_cast<size_t>(n), Vec<Dim>::Zero());
  const double u_max = max_speed();
  const double a = correction_params_.a, inv_a = 1.0 / a;
  // u_s = −D ∇C / Δt with ∇C_i = Σ_j V_j ∇_{x_i} W(x_i − x_j), W = Φ(·/a)/a^d, and the
  // per-step diffusion D = β a U Δt: a∇C is dimensionless (~ the relative nonuniformity),
  // so |u_s| ~ β U × nonuniformity. D is an explicit diffusion step and is capped at
  // 0.4 a² for stability (Taylor–Green, a = Δx: D = 0.58 a² ran, 1.16 a² diverged).
  const double D = std::min(params_.shifting * a * u_max * dt, 0.4 * a * a);
  const double scale = dt > 0.0 ? D / dt / pow_d<Dim>(a) * inv_a : 0.0;
#pragma omp parallel for schedule(static) if (parallel_rows(n))
  for (Index i = 0; i < n; ++i) {
    if (p_.kinematic[i] || !materials_[p_.material[i]].fluid()) continue;
    double sum = 0.0;
    Vec<Dim> first = Vec<Dim>::Zero(), grad_c = Vec<Dim>::Zero();
    for (Index s = neighbors_.offsets[i]; s < neighbors_.offsets[i + 1]; ++s) {
      const Index j = neighbors_.indices[s];
      const Vec<Dim> r = domain_.displacement(p_.x[i], wx_[j]) * inv_a;  // (x_j − x_i)/a
      Vec<Dim> g;
      const double phi = kernel_value_gradient<Dim>(r, g);
      sum += wV_[j] * phi;
      first += wV_[j] * phi * r;
      grad_c -= wV_[j] * g;  // ∇_{x_i} Φ((x_j − x_i)/a) = −∇_rΦ / a
    }
    if (!(sum > 0.0)) continue;
    // Not at free surfaces, where ∇C points into the liquid and shifting would push
    // particles out: the one-sidedness test of the volume correction (|Σ W r|/Σ W is ~0
    // inside, ~0.47 a at a flat boundary), with a stricter ramp, full below 0.05 a and off
    // above 0.1 a. The volume correction's 0.1–0.25 ramp let the 2D dam-break front run
    // away (rms front error 1.56 a at 20 cells, β = 8); this one gives 0.16 (0.19 off).
    const double t = std::clamp((0.1 - first.norm() / sum) / 0.05, 0.0, 1.0);
    shift_[i] = -(scale * t * t * (3.0 - 2.0 * t)) * grad_c;
  }
}

template <int Dim>
void Solver<Dim>::filter_pass(double dt) {
  PassTimer timer(timings_[kFilter]);
  if (!(params_.filter > 0.0)) return;
  const Index n = p_.size();
  const double a = correction_params_.a, inv_a = 1.0 / a;
  // Φ_ij comes from the pair table (correct_and_tabulate keeps it while the filter is on):
  // positions have not moved since the correction pass. Per particle: the rate's sound
  // speed and, S_i = Σ_{j≠i} Φ_ij over real particles: the pair weights
  // w_ij = 2Φ_ij/(S_i + S_j) are symmetric and sum to about 1 per particle, so the
  // relaxation is stable for any rate.
  const std::vector<double>& phi = pairs_.phi;
  std::vector<double> c(materials_.size());
  // Only materials that flow are filtered (c = 0 marks the others): an elastic solid's
  // own stress holds its particles, and filtering its pairs where water hits it drove the
  // default scene's rubber block to det F 0.27 and 25 m/s (design.md §3).
  for (size_t k = 0; k < materials_.size(); ++k)
    c[k] = materials_[k].flows() ? materials_[k].sound_speed() : 0.0;
  kernel_sum_.resize(static_cast<size_t>(n));
  filter_c_.resize(static_cast<size_t>(n));
#pragma omp parallel for schedule(static) if (parallel_rows(n))
  for (Index i = 0; i < n; ++i) {
    double sum = 0.0;
    for (Index s = neighbors_.offsets[i]; s < neighbors_.offsets[i + 1]; ++s) {
      const Index j = neighbors_.indices[s];
      if (j < n && j != i) sum += phi[s];
    }
    kernel_sum_[i] = sum;
    filter_c_[i] = c[p_.material[i]];
  }
  filtered_.resize(static_cast<size_t>(n));
#pragma omp parallel for schedule(static) if (parallel_rows(n))
  for (Index i = 0; i < n; ++i) {
    filtered_[i] = p_.u[i];
    const double ci = filter_c_[i];
    if (p_.kinematic[i] || ci == 0.0) continue;  // kinematic, or an elastic solid's row
    Vec<Dim> impulse = Vec<Dim>::Zero();
    const double mi = p_.m[i], Si = kernel_sum_[i];
    const Vec<Dim> ui = p_.u[i];
    const Mat<Dim> Li = p_.L[i];
    for (Index s = neighbors_.offsets[i]; s < neighbors_.offsets[i + 1]; ++s) {
      const Index j = neighbors_.indices[s];
      if (j >= n || j == i || phi[s] == 0.0 || p_.kinematic[j]) continue;
      if (filter_c_[j] == 0.0) continue;  // a pair with an elastic solid
      // Every factor below is symmetric in (i, j) or flips sign exactly, so the impulse
      // j receives is exactly minus this one: Σ m u is kept to round-off, and the
      // impulse is central (along x_j − x_i), so Σ x × m u is kept too.
      const Vec<Dim> d = domain_.displacement(p_.x[i], p_.x[j]);  // x_j − x_i
      const double r2 = d.squaredNorm();
      if (!(r2 > 1e-18 * a * a)) continue;  // coincident: no direction
      // Relax the normal relative velocity x = (u_j − u_i)·d toward what the linear field
      // gives, y = (½(L_i + L_j) d)·d, with the target clamped between 0 and x: a pair's
      // normal approach or separation speed only ever shrinks, so the filter cannot feed
      // energy into a pair (unclamped, a fluid at cfl 0.8 gained 71 % of its energy:
      // design.md §3).
      const double x = (p_.u[j] - ui).dot(d);
      const double y = std::clamp((0.5 * ((Li + p_.L[j]) * d)).dot(d), std::min(0.0, x),
                                  std::max(0.0, x));
      const double rate = std::min(1.0, params_.filter * std::max(ci, filter_c_[j]) * dt * inv_a);
      const double w = 2.0 * phi[s] / (Si + kernel_sum_[j]);
      const double mu = mi * p_.m[j] / (mi + p_.m[j]);
      impulse += (rate * w * mu * (x - y) / r2) * d;
    }
    filtered_[i] = ui + impulse / mi;
  }
#pragma omp parallel for schedule(static) if (parallel_items(n))
  for (Index i = 0; i < n; ++i) p_.u[i] = filtered_[i];
}

template <int Dim>
void Solver<Dim>::grain_stiffness() {
  grain_k_.resize(materials_.size());
  grains_ = false;
  for (size_t k = 0; k < materials_.size(); ++k) {
    grain_k_[k] = GrainContact::stiffness<Dim>(materials_[k], params_.grain_contact, params_.spacing);
    grains_ = grains_ || grain_k_[k] > 0.0;
  }
}

template <int Dim>
bool Solver<Dim>::loose_grain(Index i) const {
  const Index n = p_.size();
  const double r = GrainContact::loose * params_.spacing, r2 = r * r;
  for (Index s = neighbors_.offsets[i]; s < neighbors_.offsets[i + 1]; ++s) {
    const Index j = neighbors_.indices[s];
    if (j < n && j != i && domain_.displacement(p_.x[j], p_.x[i]).squaredNorm() <= r2) return false;
  }
  return true;
}

template <int Dim>
void Solver<Dim>::grain_pass(double dt) {
  PassTimer timer(timings_[kFilter]);
  if (!grains_) return;
  const Index n = p_.size();
  const double r0 = GrainContact::reach * params_.spacing;
  // A pair touches when both are free grains within r0: a symmetric test, so that the
  // impulses below are exactly opposite.
  auto grain = [&](Index i) { return !p_.kinematic[i] && grain_k_[p_.material[i]] > 0.0; };
  grain_count_.assign(static_cast<size_t>(n), 0);
#pragma omp parallel for schedule(static) if (parallel_rows(n))
  for (Index i = 0; i < n; ++i) {
    if (!grain(i)) continue;
    int count = 0;
    for (Index s = neighbors_.offsets[i]; s < neighbors_.offsets[i + 1]; ++s) {
      const Index j = neighbors_.indices[s];
      if (j < n && j != i && grain(j) && domain_.displacement(p_.x[j], p_.x[i]).norm() < r0) ++count;
    }
    grain_count_[i] = count;
  }
  filtered_.resize(static_cast<size_t>(n));
#pragma omp parallel for schedule(static) if (parallel_rows(n))
  for (Index i = 0; i < n; ++i) {
    filtered_[i] = p_.u[i];
    if (grain_count_[i] == 0) continue;
    Vec<Dim> impulse = Vec<Dim>::Zero();
    for (Index s = neighbors_.offsets[i]; s < neighbors_.offsets[i + 1]; ++s) {
      const Index j = neighbors_.indices[s];
      if (j >= n || j == i || grain_count_[j] == 0) continue;
      const Vec<Dim> d = domain_.displacement(p_.x[j], p_.x[i]);  // x_i − x_j
      const double r = d.norm();
      if (!(r < r0) || !(r > 0.0)) continue;
      const Vec<Dim> e = d / r;
      const double k = 0.5 * (grain_k_[p_.material[i]] + grain_k_[p_.material[j]]);
      const double mu = p_.m[i] * p_.m[j] / (p_.m[i] + p_.m[j]);
      // Shares 2/(n_i + n_j): a row's sum stays below one (grain_contact.hpp).
      const double beta = GrainContact::dashpot_share(k, mu, dt) * 2.0 / (grain_count_[i] + grain_count_[j]);
      impulse += (beta * mu * (p_.u[j] - p_.u[i]).dot(e)) * e;
    }
    filtered_[i] = p_.u[i] + impulse / p_.m[i];
  }
#pragma omp parallel for schedule(static) if (parallel_items(n))
  for (Index i = 0; i < n; ++i) p_.u[i] = filtered_[i];
}

template <int Dim>
void Solver<Dim>::advection_pass(double dt) {
  PassTimer timer(timings_[kAdvection]);
  const Index n = p_.size();
  // The blending's share per step, (1 − α_b) at the wave bound and in proportion to the
  // step's bound below it, so that its damping per unit time does not grow as the step
  // shrinks: under the viscous bound (Δt ∝ Δx²) a fixed share per step is a numerical
  // viscosity that does not converge (Poiseuille flow, 40 rows: centre speed 2.2 % low,
  // the same at 20 rows; scaled: 0.9 %, halving with Δx; benchmarks/poiseuille.py,
  // docs/design.md §3). The bound, not Δt: a step shortened to land on a frame time keeps
  // the full share (with Δt the galton_board scene, which gains energy, ran away at
  // 1.18 s). Steps past the wave bound (implicit) keep (1 − α_b).
  const double share = wave_dt_ > 0.0 ? std::min(1.0, step_bound_ / wave_dt_) : 1.0;
  const double alpha = 1.0 - (1.0 - params_.blending) * share;
  const bool constrained = !colliders_.empty() || walls_.enabled;
  shifting_velocities(dt);
  blend_.assign(static_cast<size_t>(n), Vec<Dim>::Zero());
  if (params_.conservative) wall_blend_.assign(static_cast<size_t>(n), Vec<Dim>::Zero());
  // Conservative: particles move with u + δ, δ = u^h − u less the part that would turn
  // Σ x × m u (remove_drift_torque): the smooth motion of the talk's u^h advection, which
  // keeps the zero-energy modes of nodal integration from moving particles, without its
  // torque. With x moved by u alone a vibrating plate lost 26 % of its energy in 1.5
  // periods (α_b = 0.995) and gained 78 % without blending; with u + δ it keeps 99.7 %.
  const bool own = params_.conservative;
  // The projections act per connected component of this step's neighbor graph.
  Index components = own ? label_components(n, p_.kinematic, neighbors_, component_, pairs_.mirror.data()) : 0;
  // A body split over the pieces of a distributed run is one component (partition.hpp).
  if (own && partition_.active() && partition_.components)
    components = partition_.components(component_, components);
  if (own && constrained) {
    // A particle held by a sticky obstacle exchanges momentum with it (it moves with the
    // obstacle whatever its neighbors do): it takes no share of the rigid correction, else
    // the correction would pull it off the obstacle's velocity (a sticky plate dragged the
    // fluid it touched at 0.42 instead of 0.5 m/s).
#pragma omp parallel for schedule(static) if (parallel_items(n))
    for (Index i = 0; i < n; ++i)
      if (sticks(i)) component_[i] = -1;
  }
  if (own) {
    drift_.resize(static_cast<size_t>(n));
#pragma omp parallel for schedule(static) if (parallel_items(n))
    for (Index i = 0; i < n; ++i) {
      // Fluids on the number-density pressure move with u: their energy is a function of
      // the positions, so the drift would be work their pressure does not see (a resting
      // column's pressure ended 2.2 % off hydrostatic with it, 0.50 % without).
      // Grains in contact move with u too: the drift is work no stress or contact sees,
      // and it kept a collapsed column's deposit jittering (grain_contact.hpp).
      const MaterialParams& mat = materials_[p_.material[i]];
      const bool still = p_.kinematic[i] || (params_.number_density && mat.fluid()) ||
                         (grains_ && grain_k_[p_.material[i]] > 0.0);
      drift_[i] = still ? Vec<Dim>::Zero() : Vec<Dim>(uh_[i] - p_.u[i]);
    }
    remove_drift_torque<Dim>(p_.u, p_.m, component_, components, drift_, partition_);
  }
#pragma omp parallel for schedule(static) if (parallel_items(n))
  for (Index i = 0; i < n; ++i) {
    if (p_.kinematic[i]) {  // prescribed motion: no interpolation, no blending
      p_.x[i] = domain_.wrap(p_.x[i] + p_.u[i] * dt);
      continue;
    }
    // With x^{n+1} = x^n + (u^{n+1} + δ) Δt and Σ m δ × u = 0 the symplectic Euler step
    // keeps Σ x × m u exactly.
    Vec<Dim> uh = uh_[i];
    Vec<Dim> move = own ? Vec<Dim>(p_.u[i] + drift_[i]) : uh;
    if (params_.shifting > 0.0) {
      // The shifted particle lands δx = u_s Δt away from the material point it followed:
      // first-order correction of the velocities it carries, u += L δx (Lind et al. 2012).
      const Vec<Dim> du = p_.L[i] * (shift_[i] * dt);
      p_.u[i] += du;
      uh += du;
      move = (own ? Vec<Dim>(p_.u[i] + drift_[i]) : uh) + shift_[i];
    }
    const Vec<Dim> uh_free = uh;  // before the contact conditions
    if (constrained) {
      uh = constrain(i, uh);
      move = constrain(i, move);
    }
    Vec<Dim> x = domain_.wrap(p_.x[i] + move * dt);
    if (constrained) {
      // A particle that ended inside an obstacle is put back on its surface.
      Vec<Dim> nrm;
      for (const auto& c : colliders_) {
        const double phi = c.distance(x, nrm);
        if (phi < 0.0) x -= phi * nrm;
      }
      if (walls_.enabled) {
        const double phi = walls_.distance(x, nrm);
        if (phi < 0.0) x -= phi * nrm;
      }
    }
    p_.x[i] = x;
    if (own) {
      // The blending increment splits into the pull of the neighbors, u^h − u less the
      // wall ghosts' share Σ_g N_g (u_g − u), which is projected momentum-free below, and
      // the walls' own part (that share and the contact condition's change of u^h), which
      // is the obstacles' momentum and is added as it is.
      blend_[i] = (1.0 - alpha) * (uh_free - p_.u[i] - wall_pull_[i]);
      wall_blend_[i] = (1.0 - alpha) * (uh - uh_free + wall_pull_[i]);
    } else {
      blend_[i] = (1.0 - alpha) * (uh - p_.u[i]);
    }
  }
  if (alpha < 1.0) {
    // u ← u + (1 − α_b)(u^h − u); conservative: less the rigid motion carrying the
    // increments' net momentum and angular momentum (about the new positions).
    if (params_.conservative)
      remove_net_momentum<Dim>(p_.x, p_.m, component_, components, !domain_.any_periodic(), blend_,
                               partition_);
#pragma omp parallel for schedule(static) if (parallel_items(n))
    for (Index i = 0; i < n; ++i)
      if (!p_.kinematic[i]) p_.u[i] += own ? Vec<Dim>(blend_[i] + wall_blend_[i]) : blend_[i];
  }
}

template <int Dim>
void Solver<Dim>::check_dt(double dt) const {
  // A runaway that stays finite shows as a collapsing time step: stop, naming the
  // fastest particles, when Δt falls 10^3 below its value for the material at rest, i.e.
  // a particle moves at ~1000 times the fastest sound speed (a thrown particle at 100 c
  // is legitimate; 10^4 let a column at cfl 2 reach 7e4 m/s unflagged).
  double c_max = 0.0;
  for (const auto& m : materials_) c_max = std::max(c_max, m.sound_speed());
  const double dt_rest = c_max > 0.0 ? std::min(params_.dt_max, params_.cfl * params_.spacing / c_max)
                                     : params_.dt_max;
  if (dt >= 1e-3 * dt_rest) return;
  std::vector<std::pair<double, Index>> speed;
  for (Index i = 0; i < p_.size(); ++i) speed.emplace_back(p_.u[i].norm(), i);
  const size_t shown = std::min<size_t>(5, speed.size());
  std::partial_sort(speed.begin(), speed.begin() + shown, speed.end(),
                    [](const auto& a, const auto& b) { return a.first > b.first; });
  std::ostringstream msg;
  msg << "simulation ran away at step " << steps_ << " (t = " << time_ << " s): the stable time step fell to "
      << dt << " s (" << dt / dt_rest << " of its value at rest); fastest particles, ids";
  for (size_t k = 0; k < shown; ++k)
    msg << ' ' << p_.id[speed[k].second] << " (" << speed[k].first << " m/s, material "
        << p_.material[speed[k].second] << ")";
  msg << ". Try a larger regularization, some viscosity, or a smaller cfl.";
  throw DivergenceError(msg.str());
}

template <int Dim>
void Solver<Dim>::check_pass() {
  PassTimer timer(timings_[kCheck]);
  stop_if_any([this](Index i) { return !p_.x[i].allFinite() || !p_.u[i].allFinite(); },
              "simulation", "non-finite position or velocity", last_dt_,
              "Try a smaller cfl or dt_max.");
}

template <int Dim>
template <class Bad>
void Solver<Dim>::stop_if_any(Bad bad, const char* what, const char* state, double dt,
                              const char* advice) const {
  // A piece of a distributed run checks its own rows (the halo's outer rows are stale).
  const Index n = partition_.rows(p_.size());
  Index bad_count = 0;
#pragma omp parallel for reduction(+ : bad_count) schedule(static) if (parallel_items(n))
  for (Index i = 0; i < n; ++i)
    if (bad(i)) ++bad_count;
  if (bad_count == 0) return;
  std::ostringstream msg;
  msg << what << " diverged at step " << steps_ << " (t = " << time_ << " s, dt = " << dt
      << " s): " << bad_count << " particle(s) with " << state << ", ids";
  int listed = 0;
  for (Index i = 0; i < n && listed < 10; ++i)
    if (bad(i)) {
      msg << ' ' << p_.id[i] << " (material " << p_.material[i] << ")";
      ++listed;
    }
  if (bad_count > listed) msg << " ...";
  msg << ". " << advice;
  throw DivergenceError(msg.str());
}

template class Solver<2>;
template class Solver<3>;

}  // namespace mlsrk

#pragma once
// Constitutive models of docs/design.md §8. Parameters are in SI units and were validated in
// Python (python/mlsrk/materials.py) before they reach here.
#include <algorithm>
#include <array>
#include <cmath>

#include "mlsrk/core/types.hpp"
#include "mlsrk/materials/svd.hpp"

namespace mlsrk {

// Fluid and NeoHookean are elastic (F = F_e). The others are elastoplastic, F = F_e F_p,
// with the return mapping of return_mapping.hpp on F_e:
//   Snow      snow_stomakhin2013: fixed-corotated elasticity, clamped singular values,
//             hardening exp(ξ(1 − J_p));
//   Sand      drucker_prager_klar2016: StVK on the Hencky strain, Drucker–Prager cone
//             (friction angle, cohesion), volume correction of Tampubolon et al. 2017;
//   VonMises  StVK–Hencky with a von Mises yield stress, optionally viscoplastic (clay,
//             dough; add Newtonian viscosity for pastes).
enum class MaterialKind : int { Fluid = 0, NeoHookean = 1, Snow = 2, Sand = 3, VonMises = 4 };

inline bool is_plastic(MaterialKind k) { return static_cast<int>(k) >= 2; }

// Mixing rules for per-phase parameters (mixture.hpp), weights are the concentrations c.
enum class MixRule : int { Linear = 0, Geometric = 1, Harmonic = 2 };
constexpr int kMaxPhases = 4;

struct MaterialParams {
  MaterialKind kind = MaterialKind::Fluid;
  double density = 1000.0;        // rest density ρ (kg/m^d)
  // Weakly compressible fluid: p = K/γ (J^−γ − 1) (Tait form; c² = K/ρ at rest).
  double bulk_modulus = 0.0;      // K (Pa)
  double gamma = 7.0;
  // Volume correction: per step, J relaxes toward the configuration's estimate by this
  // fraction (0: off, 1: the talk's outright replacement), F rescaled accordingly.
  // Off by default, as in Python's mlsrk.Fluid (on disordered particles the estimate is
  // noisy, and 0.05 made the resting column move within 1 000 steps, docs/design.md §5).
  double volume_relaxation = 0.0;
  bool tension = false;           // allow p < 0 (off for free-surface liquids)
  // Neo-Hookean Lamé parameters (Pa).
  double mu = 0.0;
  double lambda = 0.0;
  // Newtonian viscosity, on any material (Pa·s).
  double viscosity = 0.0;
  double bulk_viscosity = 0.0;
  // Snow (Stomakhin et al. 2013): σ_e(F_e) ∈ [1 − θc, 1 + θs], μ, λ scaled by exp(ξ(1 − J_p)).
  double theta_c = 2.5e-2;
  double theta_s = 7.5e-3;
  double hardening = 10.0;        // ξ
  // Sand (Drucker–Prager, Klár et al. 2016).
  double friction_angle = 0.5236; // φ (rad), in (0, π/2)
  double cohesion = 0.0;          // c (Pa): apex of the cone at mean stress c·cot φ
  bool volume_correction = true;  // Tampubolon et al. 2017, via log J_p
  // Rate-dependent friction μ(I) (Jop, Forterre & Pouliquen 2006): tan φ rises from
  // tan φ toward tan φ_2 with the inertial number I = γ̇ d √(ρ/p) as
  // μ(I) = tan φ + (tan φ_2 − tan φ) I / (I + I0). Off (rate independent) unless
  // grain_diameter > 0 and friction_angle_dynamic > friction_angle.
  double friction_angle_dynamic = 0.0;  // φ_2 (rad)
  double grain_diameter = 0.0;          // d (m)
  double inertial_number_i0 = 0.279;    // I0 (glass beads, Jop et al. 2006)
  // von Mises: ‖dev τ‖ ≤ √(2/3) σ_y; plastic_viscosity η > 0 relaxes the excess at rate
  // 2μ/η (Perzyna) instead of projecting at once.
  double yield_stress = 0.0;      // σ_y (Pa)
  double plastic_viscosity = 0.0; // η (Pa·s)
  // Mixture: a particle's parameters are mixed from up to kMaxPhases phase materials (their
  // indices in the solver's list) with its concentrations (mixture.hpp). phases = 0: a
  // pure material.
  int phases = 0;
  std::array<int, kMaxPhases> phase_material{{0, 0, 0, 0}};
  MixRule rule = MixRule::Linear;
  // Yield parameters follow phase 0 (the dry/strong phase) until the other phases'
  // total concentration 1 − c_0 passes yield_threshold, then blend into the mixed ones
  // over yield_width (smoothstep). yield_threshold < 0: mixed like everything else.
  double yield_threshold = -1.0;
  double yield_width = 0.1;
  // Rule for the yield parameters (may differ from `rule`: e.g. moduli linear, strength
  // harmonic, so that a little water already takes most of a solid's strength away).
  MixRule yield_rule = MixRule::Linear;

  bool viscous() const { return viscosity > 0.0 || bulk_viscosity > 0.0; }
  bool plastic() const { return is_plastic(kind); }
  // Fluids and the plastic models flow; an elastic solid (NeoHookean) keeps its shape.
  bool flows() const { return kind != MaterialKind::NeoHookean; }
  // Speed of longitudinal waves at rest, for the CFL limit.
  double sound_speed() const {
    double stiffness = kind == MaterialKind::Fluid ? bulk_modulus : lambda + 2.0 * mu;
    // Hardened snow is stiffer by up to kSnowHardMax (see snow_hardening).
    if (kind == MaterialKind::Snow) stiffness *= 5.0;
    return std::sqrt(stiffness / density);
  }
};

// Every member of MaterialParams with its name, for code that lists them all (the Python
// binding, mlsrk._core.MaterialParams): f(name, &MaterialParams::member). A member added
// to the struct is added here.
template <class F>
void for_each_material_param(F&& f) {
  f("kind", &MaterialParams::kind);
  f("density", &MaterialParams::density);
  f("bulk_modulus", &MaterialParams::bulk_modulus);
  f("gamma", &MaterialParams::gamma);
  f("volume_relaxation", &MaterialParams::volume_relaxation);
  f("tension", &MaterialParams::tension);
  f("mu", &MaterialParams::mu);
  f("lambda", &MaterialParams::lambda);
  f("viscosity", &MaterialParams::viscosity);
  f("bulk_viscosity", &MaterialParams::bulk_viscosity);
  f("theta_c", &MaterialParams::theta_c);
  f("theta_s", &MaterialParams::theta_s);
  f("hardening", &MaterialParams::hardening);
  f("friction_angle", &MaterialParams::friction_angle);
  f("cohesion", &MaterialParams::cohesion);
  f("volume_correction", &MaterialParams::volume_correction);
  f("friction_angle_dynamic", &MaterialParams::friction_angle_dynamic);
  f("grain_diameter", &MaterialParams::grain_diameter);
  f("inertial_number_i0", &MaterialParams::inertial_number_i0);
  f("yield_stress", &MaterialParams::yield_stress);
  f("plastic_viscosity", &MaterialParams::plastic_viscosity);
  f("phases", &MaterialParams::phases);
  f("phase_material", &MaterialParams::phase_material);
  f("rule", &MaterialParams::rule);
  f("yield_threshold", &MaterialParams::yield_threshold);
  f("yield_width", &MaterialParams::yield_width);
  f("yield_rule", &MaterialParams::yield_rule);
}

template <int Dim>
inline double fluid_pressure(const MaterialParams& p, double J) {
  const double pressure = p.bulk_modulus / p.gamma * (std::pow(J, -p.gamma) - 1.0);
  return p.tension ? pressure : std::max(pressure, 0.0);
}

// The equation of state solved for J: the volume ratio at which a fluid carries
// `pressure` (≥ 0), J = (1 + γ p / K)^(−1/γ).
inline double fluid_J_at_pressure(const MaterialParams& p, double pressure) {
  return std::pow(1.0 + p.gamma * pressure / p.bulk_modulus, -1.0 / p.gamma);
}

// The potential of the equation of state per unit rest volume, ψ(J) with p = −dψ/dJ:
// ψ = K/γ [(J^{1−γ} − 1)/(γ − 1) + J − 1] (γ = 1: K (J − 1 − log J)).
inline double fluid_energy_density(const MaterialParams& p, double J) {
  const double g = p.gamma;
  const double shape = g == 1.0 ? -std::log(J) : (std::pow(J, 1.0 - g) - 1.0) / (g - 1.0);
  return p.bulk_modulus / g * (shape + J - 1.0);
}

// Neo-Hookean ψ(F) = μ/2 (tr FᵀF − d) − μ log J + λ/2 log² J (the stress of cauchy_stress).
template <int Dim>
inline double neo_hookean_energy_density(const MaterialParams& p, const Mat<Dim>& F) {
  const double lj = std::log(F.determinant());
  return 0.5 * p.mu * (F.squaredNorm() - Dim) - p.mu * lj + 0.5 * p.lambda * lj * lj;
}

// Snow's hardening factor exp(ξ (1 − J_p)) is clamped to [kSnowHardMin, kSnowHardMax] so
// that compacted snow does not become arbitrarily stiff (Δt) and torn snow keeps some
// strength, as in common MPM snow codes (e.g. taichi's mpm128).
constexpr double kSnowHardMin = 0.1, kSnowHardMax = 5.0;
// Hencky strain log σ needs σ > 0: singular values of F_e below this floor (nearly
// degenerate or inverted F_e) are treated as this compression.
constexpr double kHenckyFloor = 1e-2;

inline double snow_hardening(const MaterialParams& p, double Jp) {
  return std::clamp(std::exp(p.hardening * (1.0 - Jp)), kSnowHardMin, kSnowHardMax);
}

// Kirchhoff stress τ = (∂ψ/∂F_e) F_e^T of the elastic part of a plastic material.
template <int Dim>
inline Mat<Dim> plastic_kirchhoff_stress(const MaterialParams& p, const Mat<Dim>& Fe, double Jp) {
  const Svd<Dim> s = signed_svd(Fe);
  if (p.kind == MaterialKind::Snow) {
    // Fixed corotated (Stomakhin 2012/2013): P = 2μ(F − R) + λ(J − 1) J F^{−T},
    // τ = P Fᵀ = 2μ(F − R)Fᵀ + λ(J − 1) J I, with R = U Vᵀ.
    const double h = snow_hardening(p, Jp);
    const double J = s.sigma.prod();
    Vec<Dim> diag;
    for (int k = 0; k < Dim; ++k) diag[k] = 2.0 * p.mu * h * (s.sigma[k] - 1.0) * s.sigma[k];
    diag.array() += p.lambda * h * (J - 1.0) * J;
    return s.U * diag.asDiagonal() * s.U.transpose();
  }
  // StVK on the Hencky strain ε = log σ: τ = U (2μ ε + λ tr(ε) I) Uᵀ (Klár et al. 2016).
  Vec<Dim> eps;
  for (int k = 0; k < Dim; ++k) eps[k] = std::log(std::max(s.sigma[k], kHenckyFloor));
  Vec<Dim> diag = 2.0 * p.mu * eps;
  diag.array() += p.lambda * eps.sum();
  return s.U * diag.asDiagonal() * s.U.transpose();
}

// Elastic energy per unit rest volume ψ(F_e) (for tests and diagnostics).
template <int Dim>
inline double plastic_energy_density(const MaterialParams& p, const Mat<Dim>& Fe, double Jp) {
  const Svd<Dim> s = signed_svd(Fe);
  if (p.kind == MaterialKind::Snow) {
    const double h = snow_hardening(p, Jp), J = s.sigma.prod();
    return h * (p.mu * (s.sigma.array() - 1.0).square().sum() + 0.5 * p.lambda * (J - 1.0) * (J - 1.0));
  }
  Vec<Dim> eps;
  for (int k = 0; k < Dim; ++k) eps[k] = std::log(std::max(s.sigma[k], kHenckyFloor));
  return p.mu * eps.squaredNorm() + 0.5 * p.lambda * eps.sum() * eps.sum();
}

// Elastic energy per unit rest volume of any material (F the elastic part F_e).
template <int Dim>
inline double energy_density(const MaterialParams& p, const Mat<Dim>& F, double Jp = 1.0) {
  if (p.kind == MaterialKind::Fluid) return fluid_energy_density(p, F.determinant());
  if (p.kind == MaterialKind::NeoHookean) return neo_hookean_energy_density<Dim>(p, F);
  return plastic_energy_density<Dim>(p, F, Jp);
}

// σ = σ_e(F_e) + σ_v(L). F is the elastic part F_e; J_rest = J_p J_r is the volume ratio of
// the rest of F = F_e F_p F_r, so that the Cauchy stress is τ / (J_e J_rest).
template <int Dim>
inline Mat<Dim> cauchy_stress(const MaterialParams& p, const Mat<Dim>& F, const Mat<Dim>& L,
                              double Jp = 1.0, double J_rest = 1.0) {
  const Mat<Dim> I = Mat<Dim>::Identity();
  Mat<Dim> sigma;
  const double J = F.determinant();
  if (p.kind == MaterialKind::Fluid) {
    sigma = -fluid_pressure<Dim>(p, J) * I;
  } else if (p.kind == MaterialKind::NeoHookean) {
    // Neo-Hookean: σ = (1/J)[μ(F Fᵀ − I) + λ log(J) I]
    sigma = (p.mu * (F * F.transpose() - I) + p.lambda * std::log(J) * I) / (J * J_rest);
  } else {
    sigma = plastic_kirchhoff_stress<Dim>(p, F, Jp) / (J * J_rest);
  }
  if (p.viscous()) {
    // σ_v = μ_v [L + Lᵀ − (2/d) tr(L) I] + ζ_v tr(L) I
    const double div = L.trace();
    sigma += p.viscosity * (L + L.transpose() - (2.0 / Dim) * div * I) + p.bulk_viscosity * div * I;
  }
  return sigma;
}

}  // namespace mlsrk

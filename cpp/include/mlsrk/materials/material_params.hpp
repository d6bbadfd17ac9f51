#pragma once
// The parameters of every material law (docs/design.md §8), one flat struct that the
// laws of laws/ read and mixture.hpp mixes. SI units; validated against the model table
// (material_models.hpp) before they reach here. Include material.hpp, which defines the
// member functions below through the laws.
#include <array>

namespace mlsrk {

// One value per law of laws/ (material_laws.hpp lists them; material_models.hpp names
// them for Python and the scene files).
enum class MaterialKind : int { Fluid = 0, NeoHookean = 1, Snow = 2, Sand = 3, VonMises = 4 };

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
  // From the law of `kind` (material.hpp, laws/): elastoplastic (a return map and J_p);
  // flows (fluids and the plastic laws; an elastic solid keeps its shape); a fluid (a
  // pressure of J alone, laws/elastic_law.hpp); the speed of longitudinal waves at rest,
  // for the CFL limit.
  bool plastic() const;
  bool flows() const;
  bool fluid() const;
  bool granular() const;
  double sound_speed() const;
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

}  // namespace mlsrk

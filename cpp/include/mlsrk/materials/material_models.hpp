#pragma once
// The material models, declared once (docs/design.md §8, docs/adding_a_material.md): each
// row names a model (the Python class and the scene files' `type`), the paper it comes
// from, its parameters as the user gives them (unit, range, default), how they become the
// core's MaterialParams, and whether Fluid phases may join a mixture of it. The Python
// material classes are generated from this table (python/mlsrk/materials.py); the physics
// of each kind (stress, energy, sound speed, return map) is its law in laws/
// (material_laws.hpp).
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "mlsrk/materials/material.hpp"
#include "mlsrk/time_stepping/solver_params.hpp"  // format_number, range_text

namespace mlsrk {

// A parameter as the user gives it. Numbers lie in [lo, hi] (ends open where marked). A
// default of NaN with `optional`: the parameter may be left unset (None in Python).
struct MaterialParamInfo {
  const char* name;
  double default_value;     // kRequired: no default
  double lo, hi;
  bool lo_open, hi_open;
  const char* unit;         // "deg" for angles given in degrees
  const char* doc;
  bool is_bool = false;
  bool optional = false;
  double true_value = std::numeric_limits<double>::quiet_NaN();  // a bool given for a number
};
inline const double kRequired = std::numeric_limits<double>::infinity();

struct MaterialModel {
  const char* name;   // class and scene `type`
  const char* paper;  // the model's paper name (e.g. snow_stomakhin2013), "" for textbook models
  MaterialKind kind;
  const char* doc;
  std::vector<MaterialParamInfo> params;
  bool fluid_phases;  // Fluid phases may join a mixture of this model
  // The core parameters from the user's values (in params order; NaN: an optional left unset).
  MaterialParams (*to_params)(const std::vector<double>& values);
  // Checks between parameters (throws std::invalid_argument naming them); may be null.
  void (*check)(const std::vector<double>& values);
};

namespace models {
constexpr double inf = std::numeric_limits<double>::infinity();
constexpr double kDegree = M_PI / 180.0;  // as Python's math.radians

// Lamé parameters from Young's modulus E and Poisson's ratio ν (plane strain in 2D).
inline void set_lame(MaterialParams& p, double E, double nu) {
  p.mu = E / (2.0 * (1.0 + nu));
  p.lambda = E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
}

inline MaterialParamInfo density(double d = kRequired) {
  return {"density", d, 0.0, inf, true, false, "kg/m^d", "rest density ρ"};
}
inline MaterialParamInfo youngs_modulus(double d = kRequired) {
  return {"youngs_modulus", d, 0.0, inf, true, false, "Pa", "Young's modulus E"};
}
inline MaterialParamInfo poisson_ratio(double d = kRequired) {
  return {"poisson_ratio", d, -1.0, 0.5, true, true, "1", "Poisson's ratio ν (plane strain in 2D)"};
}
inline MaterialParamInfo viscosity() {
  return {"viscosity", 0.0, 0.0, inf, false, false, "Pa·s", "Newtonian shear viscosity μ_v"};
}
inline MaterialParamInfo bulk_viscosity() {
  return {"bulk_viscosity", 0.0, 0.0, inf, false, false, "Pa·s", "Newtonian bulk viscosity ζ_v"};
}

// Values of the parameters shared by the elastic solids: density, E, ν, then `k`
// model parameters, then the two viscosities.
inline MaterialParams elastic(MaterialKind kind, const std::vector<double>& v) {
  MaterialParams p;
  p.kind = kind;
  p.density = v[0];
  set_lame(p, v[1], v[2]);
  p.viscosity = v[v.size() - 2];
  p.bulk_viscosity = v[v.size() - 1];
  return p;
}
}  // namespace models

inline const std::vector<MaterialModel>& material_models() {
  using namespace models;
  static const std::vector<MaterialModel> table = {
      {"Fluid", "", MaterialKind::Fluid,
       "Weakly compressible Newtonian fluid: p = K/γ (J^−γ − 1) (Tait), sound speed √(K/ρ); pick "
       "K so that the sound speed is about 10× the fastest flow speed.",
       {density(), {"bulk_modulus", kRequired, 0.0, inf, true, false, "Pa", "bulk modulus K"},
        viscosity(), bulk_viscosity(),
        {"gamma", 7.0, 1.0, 20.0, false, false, "1", "exponent γ of the equation of state"},
        {"volume_correction", 0.0, 0.0, 1.0, false, false, "1",
         "per step, J relaxes toward the volume estimated from the particle configuration, "
         "V_i = V0_i / Σ_j V0_j W_ij, by this fraction (the talk's fix for volume drift; 1 "
         "replaces J outright; True means 0.05). Off by default: J from F is exact for a column "
         "at rest, the estimate is noisy on disordered particles (benchmarks/RESULTS.md)",
         false, false, 0.05},
        {"tension", 0.0, 0.0, 1.0, false, false, "",
         "allow negative pressure (enclosed or periodic flows; off for free-surface liquids)", true}},
       false,
       [](const std::vector<double>& v) {
         MaterialParams p;
         p.kind = MaterialKind::Fluid;
         p.density = v[0];
         p.bulk_modulus = v[1];
         p.viscosity = v[2];
         p.bulk_viscosity = v[3];
         p.gamma = v[4];
         p.volume_relaxation = v[5];
         p.tension = v[6] != 0.0;
         return p;
       },
       nullptr},
      {"NeoHookean", "", MaterialKind::NeoHookean,
       "Compressible Neo-Hookean solid, σ = (1/J)[μ(F Fᵀ − I) + λ log(J) I]; plane strain in 2D.",
       {density(), youngs_modulus(), poisson_ratio(), viscosity(), bulk_viscosity()},
       true,
       [](const std::vector<double>& v) { return elastic(MaterialKind::NeoHookean, v); },
       nullptr},
      {"Snow", "snow_stomakhin2013", MaterialKind::Snow,
       "Snow of Stomakhin et al. 2013: fixed-corotated elasticity on F_e, singular values of F_e "
       "clamped to [1 − θc, 1 + θs], Lamé parameters hardened by exp(ξ (1 − J_p)) (clamped to "
       "[0.1, 5]). Defaults are the paper's.",
       {density(400.0), youngs_modulus(1.4e5), poisson_ratio(0.2),
        {"theta_c", 2.5e-2, 0.0, 1.0, true, true, "1", "critical compression θc"},
        {"theta_s", 7.5e-3, 0.0, inf, true, false, "1", "critical stretch θs"},
        {"hardening", 10.0, 0.0, 100.0, false, false, "1", "hardening ξ"},
        viscosity(), bulk_viscosity()},
       false,
       [](const std::vector<double>& v) {
         MaterialParams p = elastic(MaterialKind::Snow, v);
         p.theta_c = v[3];
         p.theta_s = v[4];
         p.hardening = v[5];
         return p;
       },
       nullptr},
      {"Sand", "drucker_prager_klar2016", MaterialKind::Sand,
       "Granular material of Klár et al. 2016: StVK on the Hencky strain of F_e, a Drucker–Prager "
       "cone chosen so that a sheared, non-dilatant layer slides with friction tan φ, no tension "
       "beyond the cohesion, no dilatancy; optional rate-dependent friction μ(I) (Jop, Forterre "
       "& Pouliquen 2006): μ(I) = tan φ + (tan φ_2 − tan φ) I/(I + I0), I = γ̇ d √(ρ/p). "
       "Defaults: soft sand (E = 3.5e5 Pa) for a large Δt.",
       {density(1600.0), youngs_modulus(3.5e5), poisson_ratio(0.3),
        {"friction_angle", 30.0, 0.0, 90.0, true, true, "deg", "sliding friction angle φ"},
        {"cohesion", 0.0, 0.0, inf, false, false, "Pa", "cohesion c: the cone's apex at mean stress c·cot φ"},
        {"volume_correction", 1.0, 0.0, 1.0, false, false, "",
         "give back the volume gained while grains were apart (Tampubolon et al. 2017)", true},
        viscosity(), bulk_viscosity(),
        {"dynamic_friction_angle", std::nan(""), 0.0, 90.0, true, true, "deg",
         "μ(I): friction angle φ_2 at large inertial number, in (φ, 90); with grain_diameter",
         false, true},
        {"grain_diameter", std::nan(""), 0.0, inf, true, false, "m",
         "μ(I): grain diameter d; with dynamic_friction_angle", false, true},
        {"inertial_number_i0", 0.279, 0.0, inf, true, false, "1",
         "μ(I): I0 (0.279 for the glass beads of Jop et al.)"}},
       true,
       [](const std::vector<double>& v) {
         MaterialParams p = elastic(MaterialKind::Sand, {v[0], v[1], v[2], v[6], v[7]});
         p.friction_angle = v[3] * kDegree;
         p.cohesion = v[4];
         p.volume_correction = v[5] != 0.0;
         // Without μ(I) the dynamic angle is the static one (what a mixture mixes).
         p.friction_angle_dynamic = (std::isnan(v[8]) ? v[3] : v[8]) * kDegree;
         p.grain_diameter = std::isnan(v[9]) ? 0.0 : v[9];
         p.inertial_number_i0 = v[10];
         return p;
       },
       [](const std::vector<double>& v) {
         auto text = [](double x) { return std::isnan(x) ? std::string("None") : format_number(x); };
         if (std::isnan(v[8]) != std::isnan(v[9]))
           throw std::invalid_argument(
               "dynamic_friction_angle and grain_diameter go together (μ(I) friction needs both), "
               "got dynamic_friction_angle=" + text(v[8]) + ", grain_diameter=" + text(v[9]));
         if (!std::isnan(v[8]) && !(v[8] > v[3]))
           throw std::invalid_argument("dynamic_friction_angle must be " +
                                       range_text(v[3], 90.0, true, true) + ", got " + text(v[8]));
       }},
      {"VonMises", "", MaterialKind::VonMises,
       "Clay, dough and pastes: StVK on the Hencky strain of F_e with a von Mises yield surface "
       "‖dev τ‖ ≤ √(2/3) σ_y, isochoric plastic flow; plastic_viscosity η > 0 is Perzyna "
       "viscoplasticity (the excess stress relaxes over ~η/(2μ) s).",
       {density(1500.0), youngs_modulus(2e5), poisson_ratio(0.3),
        {"yield_stress", 2e3, 0.0, inf, true, false, "Pa", "yield stress σ_y"},
        {"plastic_viscosity", 0.0, 0.0, inf, false, false, "Pa·s", "Perzyna viscosity η (0: rate independent)"},
        viscosity(), bulk_viscosity()},
       true,
       [](const std::vector<double>& v) {
         MaterialParams p = elastic(MaterialKind::VonMises, v);
         p.yield_stress = v[3];
         p.plastic_viscosity = v[4];
         return p;
       },
       nullptr},
  };
  return table;
}

inline const MaterialModel* find_material_model(const std::string& name) {
  for (const auto& m : material_models())
    if (name == m.name) return &m;
  return nullptr;
}

inline const MaterialModel& material_model(MaterialKind kind) {
  for (const auto& m : material_models())
    if (m.kind == kind) return m;
  throw std::invalid_argument("no material model of kind " + std::to_string(static_cast<int>(kind)));
}

// The mixing rule, the one place it is written: a phase may join a mixture of `mixture`'s
// kind if it is of that kind, or a Fluid phase where the model allows fluid phases (a fluid
// phase enters as a solid without shear modulus or strength, mixture.hpp).
inline bool may_join_mixture(MaterialKind mixture, MaterialKind phase) {
  return phase == mixture || (is_fluid(phase) && material_model(mixture).fluid_phases);
}

// Checks every value against its range, then the model's own check; throws
// std::invalid_argument naming the parameter, the value and the range.
inline void check_material(const MaterialModel& model, const std::vector<double>& values) {
  if (values.size() != model.params.size())
    throw std::invalid_argument(std::string(model.name) + " takes " +
                                std::to_string(model.params.size()) + " parameters");
  for (size_t k = 0; k < values.size(); ++k) {
    const MaterialParamInfo& info = model.params[k];
    const double v = values[k];
    if (info.is_bool || (info.optional && std::isnan(v))) continue;
    const bool ok = std::isfinite(v) && (info.lo_open ? v > info.lo : v >= info.lo) &&
                    (info.hi_open ? v < info.hi : v <= info.hi);
    if (!ok)
      throw std::invalid_argument(std::string(info.name) + " must be " +
                                  range_text(info.lo, info.hi, info.lo_open, info.hi_open) +
                                  ", got " + format_number(v));
  }
  if (model.check) model.check(values);
}

}  // namespace mlsrk

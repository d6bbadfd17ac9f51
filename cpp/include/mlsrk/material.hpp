#pragma once
// Constitutive models of DESIGN.md §3. Parameters are in SI units and were validated in
// Python (python/mlsrk/materials.py) before they reach here.
#include <cmath>

#include "mlsrk/types.hpp"

namespace mlsrk {

enum class MaterialKind : int { Fluid = 0, NeoHookean = 1 };

struct MaterialParams {
  MaterialKind kind = MaterialKind::Fluid;
  double density = 1000.0;        // rest density ρ (kg/m^d)
  // Weakly compressible fluid: p = K/γ (J^−γ − 1) (Tait form; c² = K/ρ at rest).
  double bulk_modulus = 0.0;      // K (Pa)
  double gamma = 7.0;
  // Volume correction: per step, J relaxes toward the configuration's estimate by this
  // fraction (0: off, 1: the talk's outright replacement), F rescaled accordingly.
  double volume_relaxation = 0.05;
  bool tension = false;           // allow p < 0 (off for free-surface liquids)
  // Neo-Hookean Lamé parameters (Pa).
  double mu = 0.0;
  double lambda = 0.0;
  // Newtonian viscosity, on any material (Pa·s).
  double viscosity = 0.0;
  double bulk_viscosity = 0.0;

  bool viscous() const { return viscosity > 0.0 || bulk_viscosity > 0.0; }
  // Speed of longitudinal waves at rest, for the CFL limit.
  double sound_speed() const {
    const double stiffness = kind == MaterialKind::Fluid ? bulk_modulus : lambda + 2.0 * mu;
    return std::sqrt(stiffness / density);
  }
};

template <int Dim>
inline double fluid_pressure(const MaterialParams& p, double J) {
  const double pressure = p.bulk_modulus / p.gamma * (std::pow(J, -p.gamma) - 1.0);
  return p.tension ? pressure : std::max(pressure, 0.0);
}

// σ = σ_e(F) + σ_v(L).
template <int Dim>
inline Mat<Dim> cauchy_stress(const MaterialParams& p, const Mat<Dim>& F, const Mat<Dim>& L) {
  const Mat<Dim> I = Mat<Dim>::Identity();
  Mat<Dim> sigma;
  const double J = F.determinant();
  if (p.kind == MaterialKind::Fluid) {
    sigma = -fluid_pressure<Dim>(p, J) * I;
  } else {
    // Neo-Hookean: σ = (1/J)[μ(F Fᵀ − I) + λ log(J) I]
    sigma = (p.mu * (F * F.transpose() - I) + p.lambda * std::log(J) * I) / J;
  }
  if (p.viscous()) {
    // σ_v = μ_v [L + Lᵀ − (2/d) tr(L) I] + ζ_v tr(L) I
    const double div = L.trace();
    sigma += p.viscosity * (L + L.transpose() - (2.0 / Dim) * div * I) + p.bulk_viscosity * div * I;
  }
  return sigma;
}

}  // namespace mlsrk

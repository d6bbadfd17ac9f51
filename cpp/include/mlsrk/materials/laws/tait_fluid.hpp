#pragma once
// Fluid: the weakly compressible fluid of the talk, Tait's equation of state
// p = K/γ (J^−γ − 1) (Batchelor 1967 §1.3 with Cole's γ = 7 for water; c² = K/ρ at rest),
// cut at p = 0 for a free-surface liquid unless `tension`. Elastic in J only: no shear
// stress (the viscous stress of material.hpp adds it).
#include <algorithm>
#include <cmath>

#include "mlsrk/materials/laws/elastic_law.hpp"

namespace mlsrk {

inline double tait_pressure(const MaterialParams& p, double J) {
  const double pressure = p.bulk_modulus / p.gamma * (std::pow(J, -p.gamma) - 1.0);
  return p.tension ? pressure : std::max(pressure, 0.0);
}

// The equation of state solved for J: the volume ratio at which a fluid carries
// `pressure` (≥ 0), J = (1 + γ p / K)^(−1/γ).
inline double tait_J_at_pressure(const MaterialParams& p, double pressure) {
  return std::pow(1.0 + p.gamma * pressure / p.bulk_modulus, -1.0 / p.gamma);
}

// The potential of the equation of state per unit rest volume, ψ(J) with p = −dψ/dJ:
// ψ = K/γ [(J^{1−γ} − 1)/(γ − 1) + J − 1] (γ = 1: K (J − 1 − log J)).
inline double tait_energy_density(const MaterialParams& p, double J) {
  const double g = p.gamma;
  const double shape = g == 1.0 ? -std::log(J) : (std::pow(J, 1.0 - g) - 1.0) / (g - 1.0);
  return p.bulk_modulus / g * (shape + J - 1.0);
}

struct TaitFluid : ElasticLaw {
  static constexpr MaterialKind kind = MaterialKind::Fluid;
  static constexpr bool flows = true;
  static constexpr bool fluid = true;
  static constexpr bool granular = false;
  static double stiffness(const MaterialParams& p) { return p.bulk_modulus; }
  static double pressure(const MaterialParams& p, double J) { return tait_pressure(p, J); }
  static double J_at_pressure(const MaterialParams& p, double pressure) { return tait_J_at_pressure(p, pressure); }
  template <int Dim>
  static Mat<Dim> stress(const MaterialParams& p, const Mat<Dim>& F, double /*Jp*/, double /*J_rest*/) {
    return -tait_pressure(p, F.determinant()) * Mat<Dim>::Identity();
  }
  template <int Dim>
  static double energy(const MaterialParams& p, const Mat<Dim>& F, double /*Jp*/) {
    return tait_energy_density(p, F.determinant());
  }
  // dσ = −p'(J) dJ I with dJ = J tr(dε): λ_t = K J^{−γ}.
  static Lame tangent(const MaterialParams& p, double J, double /*Jp*/) {
    return {p.bulk_modulus * std::pow(J, -p.gamma), 0.0};
  }
};

}  // namespace mlsrk

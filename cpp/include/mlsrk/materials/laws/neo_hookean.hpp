#pragma once
// NeoHookean: the compressible Neo-Hookean solid (Bonet & Wood 2008, eq. 6.28),
// ψ(F) = μ/2 (tr FᵀF − d) − μ log J + λ/2 log² J, σ = (1/J)[μ(F Fᵀ − I) + λ log(J) I].
#include <cmath>

#include "mlsrk/materials/laws/elastic_law.hpp"

namespace mlsrk {

template <int Dim>
inline double neo_hookean_energy_density(const MaterialParams& p, const Mat<Dim>& F) {
  const double lj = std::log(F.determinant());
  return 0.5 * p.mu * (F.squaredNorm() - Dim) - p.mu * lj + 0.5 * p.lambda * lj * lj;
}

struct NeoHookeanSolid : ElasticLaw {
  static constexpr MaterialKind kind = MaterialKind::NeoHookean;
  static constexpr bool flows = false;
  static constexpr bool fluid = false;
  static constexpr bool granular = false;
  static double stiffness(const MaterialParams& p) { return p.lambda + 2.0 * p.mu; }
  template <int Dim>
  static Mat<Dim> stress(const MaterialParams& p, const Mat<Dim>& F, double /*Jp*/, double J_rest) {
    const Mat<Dim> I = Mat<Dim>::Identity();
    const double J = F.determinant();
    return (p.mu * (F * F.transpose() - I) + p.lambda * std::log(J) * I) / (J * J_rest);
  }
  template <int Dim>
  static double energy(const MaterialParams& p, const Mat<Dim>& F, double /*Jp*/) {
    return neo_hookean_energy_density<Dim>(p, F);
  }
  static Lame tangent(const MaterialParams& p, double /*J*/, double /*Jp*/) { return {p.lambda, p.mu}; }
};

}  // namespace mlsrk
